//! Writes the P3-shaped fixtures of `tests/fixtures/p3/` (see `tests/fixtures/README.md`), or
//! with `--bench FOLDER` the instances of the criterion benchmark `p3` (for baseline timings).
#![allow(clippy::print_stdout)]
#[path = "../tests/common/mod.rs"]
mod common;
fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--bench") {
        let folder =
            std::path::PathBuf::from(args.get(1).map_or("target/p3-bench", String::as_str));
        std::fs::create_dir_all(&folder)?;
        for elements in [10usize, 20, 30, 40, 60] {
            // Exactly the benchmark's instances: α = 0.5, seed = M.
            let instance = common::p3::p3_instance(elements, 5, 2, 0.5, elements as u64);
            std::fs::write(
                folder.join(format!("bench_m{elements:02}.json")),
                starris_sdp::json::write(&instance.problem),
            )?;
        }
        println!("wrote the benchmark instances to {}", folder.display());
        return Ok(());
    }
    let folder = std::path::PathBuf::from(args.first().map_or("tests/fixtures/p3", String::as_str));
    std::fs::create_dir_all(&folder)?;
    let mut count = 0;
    for (i, elements) in [4usize, 6, 8, 10, 12, 16, 20, 30].into_iter().enumerate() {
        for (j, alpha) in [0.0, 0.3, 0.6].into_iter().enumerate() {
            let seed = 100 * i as u64 + j as u64;
            let instance = common::p3::p3_instance(elements, 5, 2, alpha, seed);
            let name = format!("p3_m{elements:02}_a{:02}.json", (alpha * 10.0) as u32);
            std::fs::write(folder.join(&name), starris_sdp::json::write(&instance.problem))?;
            count += 1;
        }
    }
    println!("wrote {count} fixtures to {}", folder.display());
    Ok(())
}
