//! Joint trajectory files: the differenced rates are exact where second-order differences are
//! (quadratics) and converge at O(h²) on a cosine; given rates are used as written; every
//! malformed file is an error naming the file, the line and what is wrong.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_sim::trajectory_file::parse_joint_trajectory;
use modex_sim::{CosineReference, JointReference};

const NAMES: [&str; 2] = ["slide", "turn"];

fn csv(rows: usize, h: f64, f: impl Fn(f64) -> [f64; 2]) -> String {
    let mut s = String::from("t_s,q_0,turn,ignored\n");
    for k in 0..rows {
        let t = k as f64 * h;
        let q = f(t);
        s.push_str(&format!("{t},{},{},x\n", q[0], q[1]));
    }
    s
}

#[test]
fn quadratics_are_differenced_exactly() {
    // q = (3t² − t, −2t² + 5): second-order differences are exact on quadratics, the ends too.
    let text = csv(11, 0.25, |t| [3.0 * t * t - t, -2.0 * t * t + 5.0]);
    let r = parse_joint_trajectory(&text, "q.csv", &NAMES)
        .unwrap()
        .to_reference()
        .unwrap();
    assert_eq!(r.period, 0.25);
    for k in 0..11 {
        let t = k as f64 * 0.25;
        assert!((r.qd[k][0] - (6.0 * t - 1.0)).abs() < 1e-12, "row {k}");
        assert!((r.qd[k][1] - (-4.0 * t)).abs() < 1e-12, "row {k}");
        assert!((r.qdd[k][0] - 6.0).abs() < 1e-10, "row {k}");
        assert!((r.qdd[k][1] + 4.0).abs() < 1e-10, "row {k}");
    }
}

#[test]
fn a_sampled_cosine_converges_at_second_order() {
    let cosine = CosineReference {
        amplitude: vec![0.015, 0.785],
        period: 2.5,
    };
    let error = |h: f64| {
        let rows = (2.5 / h).round() as usize + 1;
        let text = csv(rows, h, |t| {
            let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            cosine.sample(t, &mut q, &mut qd, &mut qdd);
            q
        });
        let r = parse_joint_trajectory(&text, "c.csv", &NAMES)
            .unwrap()
            .to_reference()
            .unwrap();
        let mut worst: f64 = 0.0;
        for k in 1..rows - 1 {
            let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            cosine.sample(k as f64 * r.period, &mut q, &mut qd, &mut qdd);
            worst = worst.max((r.qd[k][1] - qd[1]).abs());
        }
        worst
    };
    let (coarse, fine) = (error(0.01), error(0.005));
    let order = (coarse / fine).log2();
    assert!(
        (order - 2.0).abs() < 0.1,
        "order {order} ({coarse:e} → {fine:e})"
    );
}

#[test]
fn given_rates_are_used_as_written() {
    let text = "t_s,q_0,q_1,qd_0,qd_1,qdd_0,qdd_1\n\
                0,0,0,1,2,3,4\n0.1,0,0,1,2,3,4\n0.2,0,0,1,2,3,4\n";
    let r = parse_joint_trajectory(text, "g.csv", &NAMES)
        .unwrap()
        .to_reference()
        .unwrap();
    assert_eq!(r.qd, vec![vec![1.0, 2.0]; 3]);
    assert_eq!(r.qdd, vec![vec![3.0, 4.0]; 3]);
}

#[test]
fn malformed_files_name_the_file_the_line_and_the_fault() {
    let good = "t_s,q_0,q_1\n0,0,0\n0.1,0,0\n0.2,0,0\n";
    let cases: Vec<(String, &str)> = vec![
        (String::new(), "f.csv: empty file"),
        (
            good.replace("t_s", "time"),
            "f.csv: line 1: the header has no time column `t_s`",
        ),
        (
            good.replace("q_1", "q_one"),
            "no column for joint 1 (`q_1` or `turn`)",
        ),
        (
            "t_s,q_0,q_1,qd_0\n0,0,0,0\n0.1,0,0,0\n0.2,0,0,0\n".into(),
            "`qd_j` for some joints but not `qd_1`",
        ),
        (
            good.replace("0.1,0,0", "0.1,0,zero"),
            "f.csv: line 3: column `q_1`: `zero` is not a number",
        ),
        (
            good.replace("0.1,0,0", "0.1,0"),
            "f.csv: line 3: has 2 fields, the header 3",
        ),
        (
            good.replace("0.1,0,0", "0.12,0,0"),
            "f.csv: line 3: t_s = 0.12",
        ),
        (
            good.replace("0,0,0\n", "0.05,0,0\n"),
            "a reference starts at t = 0",
        ),
        (
            good.replace("0.1,0,0", "0.1,NaN,0"),
            "f.csv: line 3: NaN is not finite",
        ),
        (
            "t_s,q_0,q_1\n0,0,0\n0.1,0,0\n".into(),
            "2 rows: a reference needs at least 3",
        ),
    ];
    for (text, needle) in cases {
        let e = parse_joint_trajectory(&text, "f.csv", &NAMES).and_then(|t| t.to_reference());
        let msg = e.unwrap_err().to_string();
        assert!(msg.contains(needle), "`{needle}` not in: {msg}");
    }
}
