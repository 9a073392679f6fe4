//! The decision rule of MODEL.md §7: a claim's paired quantity over the replications, the
//! confidence interval of its mean, and a three-valued verdict against a practical threshold.

use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::error::StudyError;

/// Which side of its threshold a claim puts its quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// The claim holds when the quantity exceeds the threshold (ES − MS > 1 %).
    Above,
    /// The claim holds when the quantity stays below the threshold (an excursion < 1 m).
    Below,
}

/// A claim's practical threshold, in the unit of its quantity, and its direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    /// The smallest difference that matters (Above) or the largest that does not (Below).
    pub threshold: f64,
    /// Which side of the threshold the claim asserts.
    pub direction: Direction,
}

/// The two-sided Student-t confidence interval of the mean of a claim's per-replication
/// quantity: mean ± t_{(1+c)/2, n−1} s / √n.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Interval {
    /// n, the replications (at least 2).
    pub replications: usize,
    /// The sample mean.
    pub mean: f64,
    /// The sample standard deviation s (divisor n − 1).
    pub standard_deviation: f64,
    /// The confidence level c, in (0, 1).
    pub confidence: f64,
    /// The interval's lower end.
    pub low: f64,
    /// The interval's upper end.
    pub high: f64,
}

impl Interval {
    /// The interval of the mean of `values` at confidence `confidence`. Refused: fewer than two
    /// values (no spread to estimate), a value that is not finite (naming its position), a
    /// confidence outside (0, 1).
    pub fn of_mean(values: &[f64], confidence: f64) -> Result<Interval, StudyError> {
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(StudyError::Confidence { value: confidence });
        }
        if values.len() < 2 {
            return Err(StudyError::TooFewReplications { got: values.len() });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(StudyError::NotFinite { index, value: values[index] });
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let squares: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        let standard_deviation = (squares / (n - 1.0)).sqrt();
        let half_width =
            t_quantile((1.0 + confidence) / 2.0, n - 1.0) * standard_deviation / n.sqrt();
        Ok(Interval {
            replications: values.len(),
            mean,
            standard_deviation,
            confidence,
            low: mean - half_width,
            high: mean + half_width,
        })
    }

    /// Whether the whole interval lies strictly within ±`threshold`: no material difference.
    pub fn within(&self, threshold: f64) -> bool {
        -threshold < self.low && self.high < threshold
    }
}

/// The p quantile of Student's t with `degrees` degrees of freedom.
pub fn t_quantile(p: f64, degrees: f64) -> f64 {
    // statrs' inverse loses accuracy far beyond 1e5 degrees (1.83 for 1.96 at 1e7); there the
    // quantile is within 2e-5 of its value at 1e5.
    StudentsT::new(0.0, 1.0, degrees.min(1e5)).map(|t| t.inverse_cdf(p)).unwrap_or(f64::NAN)
}

/// A claim's verdict (MODEL.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The interval lies wholly on the claimed side of the threshold.
    Holds,
    /// The interval lies wholly on the other side (for an Above claim with a positive threshold
    /// this includes an interval within ±threshold: no material difference).
    DoesNotHold,
    /// The interval contains the threshold.
    Undecided,
}

impl Verdict {
    /// The words the reports use.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::DoesNotHold => "does not hold",
            Verdict::Undecided => "undecided",
        }
    }
}

impl Rule {
    /// The verdict of this rule on `interval`.
    pub fn decide(&self, interval: &Interval) -> Verdict {
        let (claimed, contrary) = match self.direction {
            Direction::Above => (interval.low > self.threshold, interval.high < self.threshold),
            Direction::Below => (interval.high < self.threshold, interval.low > self.threshold),
        };
        if claimed {
            Verdict::Holds
        } else if contrary {
            Verdict::DoesNotHold
        } else {
            Verdict::Undecided
        }
    }
}

/// The paired differences a_i − b_i of two schemes' (or settings') per-replication quantities,
/// replication by replication. Refused when the lengths differ.
pub fn paired_differences(a: &[f64], b: &[f64]) -> Result<Vec<f64>, StudyError> {
    if a.len() != b.len() {
        return Err(StudyError::Unpaired { left: a.len(), right: b.len() });
    }
    Ok(a.iter().zip(b).map(|(x, y)| x - y).collect())
}

/// 100 (a / b − 1), the relative gap of a over b in percent.
pub fn relative_gap_percent(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ABOVE: Rule = Rule { threshold: 1.0, direction: Direction::Above };
    const BELOW: Rule = Rule { threshold: 1.0, direction: Direction::Below };

    fn interval(values: &[f64]) -> Interval {
        Interval::of_mean(values, 0.95).unwrap()
    }

    #[test]
    fn t_quantiles_match_the_published_table() {
        // Two-sided 95% critical values (e.g. NIST/SEMATECH e-Handbook, table 1.3.6.7.2).
        for (degrees, expected) in [(1.0, 12.706205), (4.0, 2.776445), (19.0, 2.093024)] {
            let t = t_quantile(0.975, degrees);
            assert!((t - expected).abs() < 1e-6, "t(0.975, {degrees}) = {t}, table {expected}");
        }
        for (degrees, expected) in [(100.0, 1.983972), (1000.0, 1.962339), (1e7, 1.959964)] {
            let t = t_quantile(0.975, degrees);
            assert!((t - expected).abs() < 2e-5, "t(0.975, {degrees}) = {t}, table {expected}");
        }
    }

    #[test]
    fn the_interval_is_the_closed_form() {
        let i = interval(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        let half = 2.776_445_105 * 2.5f64.sqrt() / 5f64.sqrt();
        assert_eq!((i.replications, i.mean), (5, 3.0));
        assert!((i.standard_deviation - 2.5f64.sqrt()).abs() < 1e-15);
        assert!((i.low - (3.0 - half)).abs() < 1e-8 && (i.high - (3.0 + half)).abs() < 1e-8);
    }

    #[test]
    fn each_verdict_where_it_belongs() {
        // Above 1: wholly above, within ±1 (no material difference), wholly below −1, straddling.
        let above = interval(&[2.9, 3.1, 3.0, 2.8, 3.2]);
        let within = interval(&[-0.1, 0.1, 0.0, 0.05, -0.05]);
        let opposite = interval(&[-3.1, -2.9, -3.0]);
        let straddling = interval(&[0.2, 1.8, 1.0, 0.5, 1.5]);
        assert_eq!(ABOVE.decide(&above), Verdict::Holds);
        assert_eq!(ABOVE.decide(&within), Verdict::DoesNotHold);
        assert!(within.within(1.0) && !opposite.within(1.0));
        assert_eq!(ABOVE.decide(&opposite), Verdict::DoesNotHold);
        assert!(straddling.low < 1.0 && straddling.high > 1.0);
        assert_eq!(ABOVE.decide(&straddling), Verdict::Undecided);
        // Below 1: the mirror image.
        assert_eq!(BELOW.decide(&within), Verdict::Holds);
        assert_eq!(BELOW.decide(&above), Verdict::DoesNotHold);
        assert_eq!(BELOW.decide(&straddling), Verdict::Undecided);
    }

    #[test]
    fn a_large_mean_with_a_wide_interval_is_undecided() {
        // Mean 2 > 1, but two replications this far apart do not place it above 1.
        let wide = interval(&[0.0, 4.0]);
        assert_eq!(wide.mean, 2.0);
        assert_eq!(ABOVE.decide(&wide), Verdict::Undecided);
    }

    #[test]
    fn an_end_on_the_threshold_is_undecided_and_no_spread_is_a_point() {
        let point = interval(&[1.0, 1.0, 1.0]);
        assert_eq!((point.low, point.high), (1.0, 1.0));
        assert_eq!(ABOVE.decide(&point), Verdict::Undecided);
        assert_eq!(BELOW.decide(&point), Verdict::Undecided);
        assert_eq!(ABOVE.decide(&interval(&[2.0, 2.0])), Verdict::Holds);
    }

    #[test]
    fn bad_samples_are_refused_by_name() {
        assert_eq!(Interval::of_mean(&[1.0], 0.95), Err(StudyError::TooFewReplications { got: 1 }));
        assert!(matches!(
            Interval::of_mean(&[1.0, f64::NAN, 2.0], 0.95),
            Err(StudyError::NotFinite { index: 1, .. })
        ));
        assert_eq!(Interval::of_mean(&[1.0, 2.0], 1.0), Err(StudyError::Confidence { value: 1.0 }));
        assert_eq!(
            paired_differences(&[1.0, 2.0], &[1.0]),
            Err(StudyError::Unpaired { left: 2, right: 1 })
        );
        assert_eq!(paired_differences(&[3.0, 2.0], &[1.0, 2.5]), Ok(vec![2.0, -0.5]));
        assert!((relative_gap_percent(101.0, 100.0) - 1.0).abs() < 1e-12);
    }
}
