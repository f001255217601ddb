//! The samples file: every kind of bad input is refused naming its line and
//! column; `record` then `identify` end to end, with the URDF written
//! loading back to the identified parameters.

use nac_identify::Samples;
use nac_multibody::Model;
use std::path::PathBuf;
use xtask::samples_csv::{SamplesCsvError, header, read_samples, write_samples};

fn wam_path() -> PathBuf {
    xtask::study::workspace_root().join("assets/robots/wam7.urdf")
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("identify-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A valid file for 2 joints with `rows` samples (with qdd).
fn good_text(rows: usize) -> String {
    let mut s = header(2, true).join(",") + "\n";
    for k in 0..rows {
        let t = k as f64 * 0.01;
        s += &format!("{t},0.1,0.2,0.3,0.4,0.5,0.6,1.0,2.0\n");
    }
    s
}

fn read(name: &str, text: &str, n: usize, params: usize) -> Result<Samples, SamplesCsvError> {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    read_samples(&p, n, params)
}

#[test]
fn a_good_file_reads_and_round_trips() {
    let s = read("good.csv", &good_text(5), 2, 4).unwrap();
    assert_eq!(s.len(), 5);
    assert_eq!(s.tau[2..4], [1.0, 2.0]);
    assert_eq!(s.qdd.as_ref().unwrap()[0..2], [0.5, 0.6]);
    let p = tmp("good-out.csv");
    write_samples(&p, &s).unwrap();
    assert_eq!(read_samples(&p, 2, 4).unwrap(), s);
    // Without qdd columns.
    let mut s2 = s.clone();
    s2.qdd = None;
    write_samples(&p, &s2).unwrap();
    assert_eq!(read_samples(&p, 2, 4).unwrap(), s2);
}

#[test]
fn wrong_column_count_names_the_line() {
    let text = good_text(4).replacen("0.01,0.1,0.2,0.3,0.4,0.5,0.6,1.0,2.0", "0.01,0.1,0.2,0.3,0.4,0.5,0.6,1.0", 1);
    match read("count.csv", &text, 2, 4) {
        Err(SamplesCsvError::ColumnCount { line: 3, expected: 9, found: 8, .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn wrong_column_names_name_the_column() {
    let text = good_text(4).replacen("qd1", "qdot1", 1);
    match read("names.csv", &text, 2, 4) {
        Err(e @ SamplesCsvError::BadHeader { column: 5, .. }) => {
            assert!(e.to_string().contains("expected `qd1`, found `qdot1`"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    let text = good_text(4).replacen("tau1", "tau1,extra", 1);
    assert!(matches!(read("extra.csv", &text, 2, 4), Err(SamplesCsvError::BadHeader { column: 10, .. })));
}

#[test]
fn nan_and_garbage_name_line_and_column() {
    let text = good_text(4).replacen("0.02,0.1,0.2,0.3", "0.02,0.1,0.2,NaN", 1);
    match read("nan.csv", &text, 2, 4) {
        Err(SamplesCsvError::BadNumber { line: 4, column: 4, name, .. }) => assert_eq!(name, "qd0"),
        other => panic!("{other:?}"),
    }
    let text = good_text(4).replacen("0.03,0.1", "0.03,abc", 1);
    assert!(matches!(read("abc.csv", &text, 2, 4), Err(SamplesCsvError::BadNumber { line: 5, column: 2, .. })));
}

#[test]
fn time_must_increase() {
    let text = good_text(4).replacen("0.02,", "0.005,", 1);
    match read("time.csv", &text, 2, 4) {
        Err(SamplesCsvError::TimeNotIncreasing { line: 4, t, previous, .. }) => {
            assert_eq!((t, previous), (0.005, 0.01))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn fewer_samples_than_parameters_is_refused() {
    match read("few.csv", &good_text(9), 2, 20) {
        Err(SamplesCsvError::TooFewSamples { samples: 9, rows: 18, params: 20, needed: 10, .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(read("enough.csv", &good_text(10), 2, 20).is_ok());
}

#[test]
fn a_robot_with_another_joint_count_is_refused() {
    match read("joints.csv", &good_text(4), 7, 4) {
        Err(e @ SamplesCsvError::JointCount { file: 2, robot: 7, .. }) => {
            assert!(e.to_string().contains("line 1"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn record_then_identify_writes_params_urdf_and_report() {
    let data = tmp("wam-record.csv");
    let out = tmp("wam-identified");
    let args = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let wam = wam_path();
    let w = wam.to_str().unwrap();
    xtask::identify::run_record(&args(&[
        "--robot",
        w,
        "--out",
        data.to_str().unwrap(),
        "--seconds",
        "4",
        "--noise",
        "0.05",
    ]))
    .unwrap();
    xtask::identify::run_identify(&args(&[
        "--robot",
        w,
        "--data",
        data.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--ellipsoids",
    ]))
    .unwrap();
    let params = std::fs::read_to_string(out.join("params.csv")).unwrap();
    let mut lines = params.lines();
    assert_eq!(lines.next().unwrap(), "body,m,hx,hy,hz,Ixx,Iyy,Izz,Ixy,Iyz,Izx");
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    assert_eq!(rows.len(), 7);
    let identified = Model::from_urdf_file(out.join("identified.urdf")).unwrap();
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], identified.body_name(i));
        let phi: Vec<f64> = row[1..].iter().map(|x| x.parse().unwrap()).collect();
        let got = identified.link_params(i);
        for k in 0..10 {
            assert!(
                (phi[k] - got[k]).abs() <= 1e-9 * (1.0 + phi[k].abs()),
                "body {i} entry {k}: {} vs {}",
                phi[k],
                got[k]
            );
        }
        assert!(nac_spd::is_consistent(got));
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("least squares") && report.contains("Newton:"), "{report}");
}
