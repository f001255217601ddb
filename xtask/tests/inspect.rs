//! `cargo xtask inspect URDF` on the bundled UR5 and Panda, through the built
//! binary: its printed report is checked against figures read from the URDF
//! file by a small reader of this test's own (not the loader): joint names,
//! types and limits, which links are merged into which body, masses, centre-of-mass
//! offsets, triangle margins (principal moments computed here), the warnings
//! and the ignored elements. Anchors from `docs/robots.md` (joint counts,
//! the merged fingers, the UR5's nearly inconsistent wrists) make sure the
//! reader found what the docs describe, so no check passes vacuously.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// The triangle margin below which a body is reported nearly inconsistent
/// (the value the issue and `docs/robots.md` state).
const THRESHOLD: f64 = 0.01;

/// One `<link>` as written in the file (inertial `rpy` is 0 in both files).
#[derive(Debug, Default)]
struct FileLink {
    mass: f64,
    com: [f64; 3],
    /// Inertia about the centre of mass.
    inertia: [[f64; 3]; 3],
}

/// One `<joint>` as written in the file.
#[derive(Debug)]
struct FileJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    limits: Option<(f64, f64)>,
}

/// A URDF file read by plain text search (enough for machine-written files).
struct FileRobot {
    /// The text without comments.
    text: String,
    links: BTreeMap<String, FileLink>,
    joints: Vec<FileJoint>,
}

/// `text` with every `open ... close` span removed.
fn strip(text: &str, open: &str, close: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(open) {
        out += &rest[..i];
        let end = rest[i..].find(close).map_or(rest.len(), |j| i + j + close.len());
        rest = &rest[end..];
    }
    out + rest
}

/// Every `<tag ...>body</tag>` or `<tag .../>` in `text`: (opening tag, body).
fn elements<'a>(text: &'a str, tag: &str) -> Vec<(&'a str, &'a str)> {
    let open = format!("<{tag}");
    let close = format!("</{tag}>");
    let mut found = Vec::new();
    let mut at = 0;
    while let Some(i) = text[at..].find(&open).map(|i| at + i) {
        let after = i + open.len();
        if !text[after..].starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/') {
            at = after;
            continue;
        }
        let end = after + text[after..].find('>').expect("tag closed");
        let head = &text[i..=end];
        if head.ends_with("/>") {
            found.push((head, ""));
            at = end + 1;
        } else {
            let stop = end + text[end..].find(&close).expect("element closed");
            found.push((head, &text[end + 1..stop]));
            at = stop + close.len();
        }
    }
    found
}

fn attr(head: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let mut at = 0;
    while let Some(i) = head[at..].find(&key).map(|i| at + i) {
        if head[..i].ends_with(char::is_whitespace) {
            let v = &head[i + key.len()..];
            return Some(v[..v.find('"').expect("attribute closed")].to_string());
        }
        at = i + key.len();
    }
    None
}

fn num(head: &str, name: &str) -> f64 {
    attr(head, name).map_or(0.0, |v| v.trim().parse().unwrap_or_else(|e| panic!("{name}={v}: {e}")))
}

fn child_attr(body: &str, tag: &str, name: &str) -> String {
    let (head, _) = elements(body, tag).into_iter().next().unwrap_or_else(|| panic!("no <{tag}> in {body}"));
    attr(head, name).unwrap_or_else(|| panic!("no {name} in {head}"))
}

impl FileRobot {
    fn read(path: &str) -> Self {
        let raw = std::fs::read_to_string(xtask::study::workspace_root().join(path)).unwrap();
        let text = strip(&raw, "<!--", "-->");
        // <transmission> holds <joint name=..> elements of its own.
        let tree = strip(&strip(&text, "<transmission", "</transmission>"), "<gazebo", "</gazebo>");
        let mut links = BTreeMap::new();
        for (head, body) in elements(&tree, "link") {
            let mut link = FileLink::default();
            if let Some((_, inertial)) = elements(body, "inertial").into_iter().next() {
                link.mass = child_attr(inertial, "mass", "value").parse().unwrap();
                if let Some((o, _)) = elements(inertial, "origin").into_iter().next() {
                    let xyz: Vec<f64> =
                        attr(o, "xyz").unwrap_or_default().split_whitespace().map(|x| x.parse().unwrap()).collect();
                    link.com.copy_from_slice(&xyz);
                    let rpy = attr(o, "rpy").unwrap_or_default();
                    assert!(rpy.split_whitespace().all(|x| x.parse::<f64>() == Ok(0.0)), "inertial rpy {rpy}");
                }
                let (i, _) = elements(inertial, "inertia")[0];
                let (xx, yy, zz) = (num(i, "ixx"), num(i, "iyy"), num(i, "izz"));
                let (xy, yz, xz) = (num(i, "ixy"), num(i, "iyz"), num(i, "ixz"));
                link.inertia = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]];
            }
            links.insert(attr(head, "name").unwrap(), link);
        }
        let joints = elements(&tree, "joint")
            .into_iter()
            .map(|(head, body)| FileJoint {
                name: attr(head, "name").unwrap(),
                kind: attr(head, "type").unwrap(),
                parent: child_attr(body, "parent", "link"),
                child: child_attr(body, "child", "link"),
                limits: elements(body, "limit").first().map(|(l, _)| (num(l, "lower"), num(l, "upper"))),
            })
            .collect();
        FileRobot { text, links, joints }
    }

    fn root(&self) -> String {
        let children: BTreeSet<&str> = self.joints.iter().map(|j| j.child.as_str()).collect();
        let roots: Vec<&String> = self.links.keys().filter(|l| !children.contains(l.as_str())).collect();
        assert_eq!(roots.len(), 1, "{roots:?}");
        roots[0].clone()
    }

    /// The body (moving link, or the root) a link belongs to: up through
    /// fixed joints.
    fn body_of(&self, link: &str) -> String {
        match self.joints.iter().find(|j| j.child == link) {
            Some(j) if j.kind == "fixed" => self.body_of(&j.parent),
            _ => link.to_string(),
        }
    }

    /// The links of `body` (itself and those merged into it), in name order.
    fn cluster(&self, body: &str) -> Vec<&str> {
        self.links.keys().filter(|l| self.body_of(l) == body).map(String::as_str).collect()
    }

    fn mass_of(&self, body: &str) -> f64 {
        self.cluster(body).iter().map(|l| self.links[*l].mass).sum()
    }

    /// Start tags `<tag` outside comments.
    fn count(&self, tag: &str) -> usize {
        elements(&self.text, tag).len()
    }
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (closed form), checked
/// against its trace and determinant.
fn principal_moments(a: [[f64; 3]; 3]) -> [f64; 3] {
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let p1 = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
    let tr = a[0][0] + a[1][1] + a[2][2];
    let mut e = if p1 == 0.0 {
        [a[0][0], a[1][1], a[2][2]]
    } else {
        let q = tr / 3.0;
        let p = (((a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1) / 6.0).sqrt();
        let mut b = a;
        for i in 0..3 {
            b[i][i] -= q;
            for j in 0..3 {
                b[i][j] /= p;
            }
        }
        let phi = (det3(b) / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
        let e1 = q + 2.0 * p * phi.cos();
        let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
        [e1, 3.0 * q - e1 - e3, e3]
    };
    e.sort_by(f64::total_cmp);
    assert!((e.iter().sum::<f64>() - tr).abs() <= 1e-12 * tr.abs().max(1.0));
    assert!((e[0] * e[1] * e[2] - det3(a)).abs() <= 1e-9 * e[2].powi(3), "{e:?} {a:?}");
    e
}

fn triangle_margin(link: &FileLink) -> f64 {
    let [j1, j2, j3] = principal_moments(link.inertia);
    (j1 + j2 - j3) / (j1 + j2 + j3)
}

fn norm(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The printed report, run as a user would from the workspace root.
fn inspect(path: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["inspect", path])
        .current_dir(xtask::study::workspace_root())
        .output()
        .unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    stdout
}

/// The whitespace-split rows of the table whose header starts with `head`.
fn table<'a>(report: &'a str, head: &str) -> Vec<Vec<&'a str>> {
    report
        .lines()
        .skip_while(|l| !l.trim_start().starts_with(head))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().collect())
        .collect()
}

fn close(printed: &str, expected: f64, what: &str) {
    let v: f64 = printed.parse().unwrap_or_else(|e| panic!("{what}: `{printed}`: {e}"));
    assert!(v == expected || (v - expected).abs() <= 6e-5, "{what}: printed {printed}, the file gives {expected:.6}");
}

/// What `docs/robots.md` says of the robot, to anchor the file reader.
struct Anchors {
    path: &'static str,
    moving_joints: usize,
    /// Links the docs say are merged, and the body they land in.
    merged: &'static [(&'static str, &'static str)],
    /// Bodies with a triangle margin below the threshold (subset check).
    nearly_inconsistent: &'static [&'static str],
    /// Elements the loader must report as ignored.
    ignored: &'static [&'static str],
}

fn check(a: &Anchors) {
    let file = FileRobot::read(a.path);
    let report = inspect(a.path);
    let root = file.root();
    let robot = a.path.rsplit('/').next().unwrap().trim_end_matches(".urdf");
    let moving: Vec<&FileJoint> = file.joints.iter().filter(|j| j.kind != "fixed").collect();
    assert_eq!(moving.len(), a.moving_joints, "joints in the file");
    assert!(
        report.starts_with(&format!(
            "robot `{robot}` from {}: {} moving joints, base `{root}`\n",
            a.path, a.moving_joints
        )),
        "{report}"
    );

    // Joints: names, types, parents and limits, in order.
    let joints = table(&report, "#  joint");
    assert_eq!(joints.len(), moving.len(), "{report}");
    for (row, j) in joints.iter().zip(&moving) {
        // The parent printed is the body the parent link was merged into.
        let parent = file.body_of(&j.parent);
        assert_eq!((row[1], row[2], row[3]), (j.name.as_str(), j.kind.as_str(), parent.as_str()), "{row:?}");
        let (lo, hi) = j.limits.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        close(row[4], lo, &format!("{} lower", j.name));
        close(row[5], hi, &format!("{} upper", j.name));
    }

    // Bodies: the moving joints' children, with what is merged into them.
    let bodies = table(&report, "#  body");
    assert_eq!(bodies.len(), moving.len(), "{report}");
    let mut expected_warnings = BTreeSet::new();
    for (row, j) in bodies.iter().zip(&moving) {
        let body = j.child.as_str();
        assert_eq!(row[1], body);
        close(row[2], file.mass_of(body), &format!("mass of {body}"));
        let merged: BTreeSet<&str> = row[6..].iter().map(|s| s.trim_end_matches(',')).collect();
        let cluster: BTreeSet<&str> = file.cluster(body).into_iter().filter(|l| *l != body).collect();
        assert_eq!(merged, cluster, "links merged into {body}");
        // Where no other massive link is merged in, the body's centre of
        // mass and principal moments are the link's own, as in the file.
        let massive = file.cluster(body).iter().filter(|l| file.links[**l].mass > 0.0).count();
        let printed_tri: f64 = row[5].parse().unwrap();
        if massive == 1 {
            let link = &file.links[body];
            close(row[3], norm(link.com), &format!("|com| of {body}"));
            let tri = triangle_margin(link);
            close(row[5], tri, &format!("triangle margin of {body}"));
            assert!((tri - THRESHOLD).abs() > 1e-3, "{body}: too close to the threshold to test");
        }
        if printed_tri < THRESHOLD {
            expected_warnings
                .insert(format!("link `{body}` is nearly inconsistent (triangle margin {} < 0.01)", row[5]));
        }
    }
    for name in a.nearly_inconsistent {
        assert!(triangle_margin(&file.links[*name]) < THRESHOLD, "{name}: the docs' nearly inconsistent link");
    }

    // Total mass: every link of the file is in a moving body or the base.
    let total: f64 = file.links.values().map(|l| l.mass).sum();
    let base = file.mass_of(&root);
    let line = report.lines().find(|l| l.starts_with("total moving mass")).expect("total mass line");
    assert_eq!(line, format!("total moving mass {:.4} kg (base {base:.4} kg)", total - base), "{report}");

    // Merged fixed links: one warning per fixed joint, naming its body.
    for j in file.joints.iter().filter(|j| j.kind == "fixed") {
        expected_warnings.insert(format!(
            "link `{}` is fixed: merged into `{}` and kept as a frame",
            j.child,
            file.body_of(&j.parent)
        ));
    }
    for (link, into) in a.merged {
        assert_eq!(file.body_of(link), *into, "docs: {link} merged into {into}");
    }
    let warnings: BTreeSet<String> = report
        .lines()
        .filter_map(|l| l.strip_prefix("  - "))
        .map(|w| w.split(": relative parameter errors").next().unwrap().to_string())
        .collect();
    assert_eq!(warnings, expected_warnings, "{report}");
    assert!(report.contains(&format!("{} warnings:\n", expected_warnings.len())), "{report}");
    for name in a.nearly_inconsistent {
        assert!(warnings.iter().any(|w| w.starts_with(&format!("link `{name}` is nearly inconsistent"))), "{name}");
    }

    // Ignored elements, counted in the file.
    let line = report.lines().find(|l| l.starts_with("ignored (no effect on dynamics): ")).expect("ignored line");
    for tag in a.ignored {
        let n = file.count(tag);
        assert!(n > 0, "<{tag}> in the file");
        assert!(line.contains(&format!("{n} <{tag}>")), "{line}");
    }
}

#[test]
fn inspect_ur5_matches_the_file() {
    check(&Anchors {
        path: "assets/robots/ur5.urdf",
        moving_joints: 6,
        merged: &[("base_link", "world"), ("ee_link", "wrist_3_link"), ("tool0", "wrist_3_link")],
        // docs/robots.md: ixx + iyy barely above izz on the three wrist links.
        nearly_inconsistent: &["wrist_1_link", "wrist_2_link", "wrist_3_link"],
        ignored: &["gazebo", "transmission"],
    });
}

#[test]
fn inspect_panda_matches_the_file() {
    check(&Anchors {
        path: "assets/robots/panda.urdf",
        moving_joints: 7,
        // docs/robots.md: the fingers (15 g each) merged into the hand, on
        // the last moving link.
        merged: &[
            ("panda_hand", "panda_link7"),
            ("panda_leftfinger", "panda_link7"),
            ("panda_rightfinger", "panda_link7"),
        ],
        // docs/robots.md: four links only just consistent.
        nearly_inconsistent: &["panda_link1", "panda_link2", "panda_link5", "panda_link6"],
        ignored: &["safety_controller"],
    });
}
