//! What the batch tests share: the preset's coefficients and a batch of rings that differ.
// each test file uses what it needs of this
#![allow(dead_code)]

use tyre_ring_core::lanes::Isa;
use tyre_ring_core::{Ring, Uniform};

/// The preset tyre's uniform coefficients (pirelli-175-70-r13).
pub fn preset() -> Uniform {
    Uniform {
        mass: 0.05,
        s_f: 11654.1,
        d_f: 0.999496,
        s_n: 207545.0,
        d_n: 3.86701,
        s_b: 0.0,
    }
}

/// Rings that differ in every coefficient; every third has bending stiffness.
pub fn rings(batch: usize, n: usize) -> Vec<Ring> {
    (0..batch)
        .map(|k| {
            let f = 1.0 + 0.05 * k as f64;
            let u = Uniform {
                mass: preset().mass * (1.0 + 0.01 * k as f64),
                s_f: preset().s_f * f,
                d_f: preset().d_f * f,
                s_n: preset().s_n / f,
                d_n: preset().d_n * f,
                s_b: if k % 3 == 1 { 25.0 * f } else { 0.0 },
            };
            Ring::uniform(n, 0.6, u).unwrap()
        })
        .collect()
}

/// Run the test `name` of this test binary again in a child process for each instruction set
/// below the best one this CPU runs (`TYRE_RING_ISA`), and check that the child ran that set (it
/// prints "instruction set NAME"). Returns the sets covered, the best first; nothing in a child.
pub fn rerun_on_lower_isas(name: &str) -> Vec<&'static str> {
    if std::env::var_os("TYRE_RING_ISA").is_some() {
        return Vec::new(); // a child: the parent checks each set
    }
    let best = Isa::detect();
    let mut covered = vec![best.name()];
    let lower: &[&'static str] = match best {
        Isa::Avx512 => &["avx2", "baseline"],
        Isa::Avx2 => &["baseline"],
        Isa::Baseline => &[],
    };
    let exe = std::env::current_exe().unwrap();
    for isa in lower {
        let out = std::process::Command::new(&exe)
            .args(["--exact", name, "--nocapture"])
            .env("TYRE_RING_ISA", isa)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{isa}: {stderr}");
        assert!(
            stderr.contains(&format!("instruction set {isa}")),
            "the child ran another set: {stderr}"
        );
        covered.push(isa);
    }
    covered
}
