//! The reader's tests: a layer as `pxr` writes it, aerate's own stages, and
//! what is refused.

use super::*;
use crate::io::{Attribute, PointCloud, Values, usd};

const PXR: &str = r#"#usda 1.0
(
defaultPrim = "sim"
timeCodesPerSecond = 25
upAxis = "Y"
)

def Xform "sim"
{
def Points "water" (
    'a "quoted" comment'
)
{
    int64[] ids = [3, 4]
    point3f[] points = [(0, 1.5, 2e-8), (-3, 4, 5)]
    float[] primvars:density = [1000, 999.5] (
        interpolation = "vertex"
    )
    vector3f[] velocities = [(0, 1, 2), (3, 4, 5)]
    float[] widths = [0.1, 0.1]
}
}
"#;

#[test]
fn a_pxr_layer_gives_its_points_velocities_and_ids() {
    let c = parse(PXR.as_bytes()).unwrap();
    assert_eq!(c.positions, vec![[0.0, 1.5, 2e-8], [-3.0, 4.0, 5.0]]);
    assert_eq!(
        c.attribute("velocity").unwrap().values,
        Values::Float(vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    );
    assert_eq!(c.attribute("id").unwrap().values, Values::Int(vec![3, 4]));
}

#[test]
fn our_own_stages_read_back_one_frame_or_the_samples_by_time() {
    let cloud = PointCloud {
        positions: vec![[0.25, 1.0, -2.0]],
        attributes: vec![Attribute {
            name: "id".into(),
            components: 1,
            values: Values::Int(vec![9]),
        }],
    };
    let mut out = Vec::new();
    usd::encode_into(&cloud, &usd::Stage::default(), &mut out).unwrap();
    assert_eq!(parse(&out).unwrap(), cloud);
    // A bubble's widths and primvars come back as its radius and
    // attributes (a constant primvar, one value for all, is left out).
    let text = String::from_utf8(out).unwrap().replace(
        "    int64[] ids = [9]\n",
        "    int64[] ids = [9]\n    float[] widths = [0.5]\n    float[] primvars:age = [1.25]\n    int[] primvars:type = [1]\n    color3f[] primvars:displayColor = [(1, 0, 0), (0, 1, 0)]\n",
    );
    let b = parse(text.as_bytes()).unwrap();
    assert_eq!(
        b.attribute("radius").unwrap().values,
        Values::Float(vec![0.25])
    );
    assert_eq!(
        b.attribute("age").unwrap().values,
        Values::Float(vec![1.25])
    );
    assert_eq!(b.attribute("type").unwrap().values, Values::Int(vec![1]));
    assert!(b.attribute("displayColor").is_none());
    let sampled = "#usda 1.0\n(\n    startTimeCode = 2\n    endTimeCode = 2\n)\ndef Points \"p\"\n{\n    point3f[] points.timeSamples = {\n        1: [(1, 1, 1)],\n        2: [(2, 2, 2)],\n    }\n}\n";
    assert_eq!(
        parse(sampled.as_bytes()).unwrap().positions,
        vec![[2.0, 2.0, 2.0]]
    );
    let many = sampled.replace("startTimeCode = 2", "startTimeCode = 1");
    let e = parse(many.as_bytes()).unwrap_err().to_string();
    assert!(e.contains("2 time samples"), "{e}");
}

#[test]
fn what_is_not_water_is_named() {
    let e = |s: &str| parse(s.as_bytes()).unwrap_err().to_string();
    assert!(e("PXR-USDC").contains("binary USD"));
    assert!(e("ply\n").contains("not a USD text file"));
    assert!(e("#usda 1.0\ndef Mesh \"m\"\n{\n}\n").contains("no `Points` prim"));
    let two = "#usda 1.0\ndef Points \"a\"\n{\n}\ndef Xform \"x\"\n{\n    def Points \"b\"\n    {\n        point3f[] points = [(1, 2, 3)]\n    }\n}\n";
    assert!(
        e(two).contains("/a, /x/b") && e(two).contains("--usd-prim"),
        "{}",
        e(two)
    );
    // --usd-prim picks one, by its path.
    let b = parse_with(two.as_bytes(), Some(prim_key("/x/b"))).unwrap();
    assert_eq!(b.positions, vec![[1.0, 2.0, 3.0]]);
    let none = parse_with(two.as_bytes(), Some(prim_key("/b")))
        .unwrap_err()
        .to_string();
    assert!(none.contains("Points prims: /a, /x/b"), "{none}");
    let moved = PXR.replace(
        "int64[] ids",
        "double3 xformOp:translate = (1, 0, 0)\n        uniform token[] xformOpOrder = [\"xformOp:translate\"]\n        int64[] ids",
    );
    assert!(e(&moved).contains("under a transform"), "{}", e(&moved));
    assert!(
        e("#usda 1.0\ndef Points \"a\"\n{\n    point3f[] points = [(1, 2)]\n}\n").contains("`,`")
    );
    assert!(
        e("#usda 1.0\ndef Points \"a\"\n{\n    point3f[] points = [(1, 2, 3)\n")
            .contains("not closed")
    );
    let deep = format!(
        "#usda 1.0\ndef Points \"a\"\n{{\n    float[] x = {}\n}}\n",
        "[".repeat(2000)
    );
    assert!(e(&deep).contains("too deep"), "{}", e(&deep));
}

#[test]
fn a_layer_of_a_whole_sequence_gives_a_frame_a_time_code() {
    // Points and velocities sampled at 1, 2 and 3; ids one default for all
    // times, widths one sample (which holds at every time, as in USD).
    let layer = "#usda 1.0\n(\n    startTimeCode = 1\n    endTimeCode = 3\n)\ndef Points \"water\"\n{\n    int64[] ids = [7, 8]\n    point3f[] points.timeSamples = {\n        1: [(1, 0, 0), (1, 1, 1)],\n        2: [(2, 0, 0), (2, 1, 1)],\n        3: [(3, 0, 0), (3, 1, 1)],\n    }\n    vector3f[] velocities.timeSamples = {\n        1: [(0, -1, 0), (0, -1, 0)],\n        2: [(0, -2, 0), (0, -2, 0)],\n        3: [(0, -3, 0), (0, -3, 0)],\n    }\n    float[] widths.timeSamples = {\n        1: [0.5, 0.5],\n    }\n}\n";
    assert_eq!(time_codes(layer.as_bytes()).unwrap(), vec![1.0, 2.0, 3.0]);
    let c = parse_at(layer.as_bytes(), None, Some(2.0)).unwrap();
    assert_eq!(c.positions, vec![[2.0, 0.0, 0.0], [2.0, 1.0, 1.0]]);
    assert_eq!(
        c.attribute("velocity").unwrap().values,
        Values::Float(vec![0.0, -2.0, 0.0, 0.0, -2.0, 0.0])
    );
    assert_eq!(c.attribute("id").unwrap().values, Values::Int(vec![7, 8]));
    assert_eq!(
        c.attribute("radius").unwrap().values,
        Values::Float(vec![0.25, 0.25])
    );
    // Read through the layer's index, each frame is the same.
    let ix = index(layer.as_bytes()).unwrap();
    for t in [1.0, 2.0, 3.0] {
        assert_eq!(
            parse_indexed(layer.as_bytes(), &ix, None, Some(t)).unwrap(),
            parse_at(layer.as_bytes(), None, Some(t)).unwrap()
        );
    }
    let e = parse_at(layer.as_bytes(), None, Some(4.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("3 time samples, none at time code 4"), "{e}");
    let e = parse(layer.as_bytes()).unwrap_err().to_string();
    assert!(e.contains("give the file alone as the input"), "{e}");
    // One sample, or default values: no sequence.
    assert!(time_codes(PXR.as_bytes()).unwrap().is_empty());
}
