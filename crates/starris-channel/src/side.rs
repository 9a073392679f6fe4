//! The two sides of the surface, and values kept per side.

use std::ops::{Index, IndexMut};

/// The user-side label, as it appears in scenario files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    /// The reflection space `x > x_R`, where the UAV flies.
    Reflection,
    /// The transmission space `x < x_R`, behind the surface.
    Transmission,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Side::Reflection => "reflection",
            Side::Transmission => "transmission",
        })
    }
}

impl Side {
    /// Both sides, reflection first (the order of [`PerSide`]'s serialised pair).
    pub const BOTH: [Side; 2] = [Side::Reflection, Side::Transmission];
}

/// One value per side of the surface, indexed by [`Side`]; serialised as the pair
/// `[reflection, transmission]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PerSide<T> {
    /// The reflection side's value.
    pub reflection: T,
    /// The transmission side's value.
    pub transmission: T,
}

impl<T> PerSide<T> {
    /// `value` on both sides.
    pub fn both(value: T) -> PerSide<T>
    where
        T: Clone,
    {
        PerSide { reflection: value.clone(), transmission: value }
    }

    /// The values `f(side)` of both sides.
    pub fn from_fn(mut f: impl FnMut(Side) -> T) -> PerSide<T> {
        PerSide { reflection: f(Side::Reflection), transmission: f(Side::Transmission) }
    }

    /// `f` applied to each side's value.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> PerSide<U> {
        PerSide { reflection: f(self.reflection), transmission: f(self.transmission) }
    }

    /// The values, reflection first.
    pub fn iter(&self) -> impl Iterator<Item = &T> {
        [&self.reflection, &self.transmission].into_iter()
    }

    /// The sides with their values, reflection first.
    pub fn by_side(&self) -> impl Iterator<Item = (Side, &T)> {
        [(Side::Reflection, &self.reflection), (Side::Transmission, &self.transmission)].into_iter()
    }
}

impl<T> Index<Side> for PerSide<T> {
    type Output = T;
    fn index(&self, side: Side) -> &T {
        match side {
            Side::Reflection => &self.reflection,
            Side::Transmission => &self.transmission,
        }
    }
}

impl<T> IndexMut<Side> for PerSide<T> {
    fn index_mut(&mut self, side: Side) -> &mut T {
        match side {
            Side::Reflection => &mut self.reflection,
            Side::Transmission => &mut self.transmission,
        }
    }
}

impl<T: serde::Serialize> serde::Serialize for PerSide<T> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        [&self.reflection, &self.transmission].serialize(serializer)
    }
}

impl<'de, T: serde::Deserialize<'de>> serde::Deserialize<'de> for PerSide<T> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let [reflection, transmission] = <[T; 2]>::deserialize(deserializer)?;
        Ok(PerSide { reflection, transmission })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_side_values_are_indexed_by_side_and_serialised_as_a_pair() {
        let mut values = PerSide::from_fn(|side| side == Side::Reflection);
        assert_eq!(values, PerSide { reflection: true, transmission: false });
        values[Side::Transmission] = true;
        assert!(values[Side::Transmission] && values[Side::Reflection]);
        let sizes = PerSide { reflection: 3, transmission: 5 };
        assert_eq!(sizes.map(|n| 2 * n), PerSide { reflection: 6, transmission: 10 });
        let sides: Vec<Side> = sizes.by_side().map(|(side, _)| side).collect();
        assert_eq!(sides, Side::BOTH);
        assert_eq!(sizes.iter().sum::<i32>(), 8);
        let text = serde_json::to_string(&sizes).unwrap();
        assert_eq!(text, "[3,5]");
        assert_eq!(serde_json::from_str::<PerSide<i32>>(&text).unwrap(), sizes);
        assert!(serde_json::from_str::<PerSide<i32>>("[3]").is_err());
    }
}
