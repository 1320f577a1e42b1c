use super::*;
use alloc::string::ToString;

#[test]
fn defaults_are_valid_in_both_dimensions() {
    assert_eq!(Params::default().validate(), Ok(()));
    let two = Params::default().for_dimension(Dimension::Two);
    assert_eq!(two.validate(), Ok(()));
    assert_eq!(two.emit_water_above_min, 2);
    assert_eq!(two.isolated_dry_min, 7);
}

#[test]
fn bad_values_name_the_field() {
    let cases: [(Params, &str); 7] = [
        (
            Params {
                cell_size: -1.0,
                ..Params::default()
            },
            "cell_size",
        ),
        (
            Params {
                cell_size: f32::NAN,
                ..Params::default()
            },
            "cell_size",
        ),
        (
            Params {
                radius_min: 0.2,
                radius_max: 0.1,
                ..Params::default()
            },
            "radius_max",
        ),
        (
            Params {
                emit_water_above_min: 10,
                ..Params::default()
            },
            "emit_water_above_min",
        ),
        (
            Params {
                isolated_dry_min: 28,
                ..Params::default()
            },
            "isolated_dry_min",
        ),
        (
            Params::default().for_dimension(Dimension::Two).with_emit(4),
            "emit_water_above_min",
        ),
        (
            Params {
                bounds: Some(Aabb::new(Vec3::ONE, Vec3::ZERO)),
                ..Params::default()
            },
            "bounds",
        ),
    ];
    for (p, field) in cases {
        let e = p.validate().expect_err(field);
        assert_eq!(e.field, field);
        let msg = alloc::format!("{e}");
        assert!(msg.contains(field), "{msg}");
    }
}

impl Params {
    fn with_emit(mut self, n: u32) -> Self {
        self.emit_water_above_min = n;
        self
    }
}

#[test]
fn from_spacing_scales_and_rejects_nonsense() {
    let p = Params::from_spacing(0.04).unwrap();
    assert!((p.cell_size - 0.08).abs() < 1e-7);
    assert!((p.radius_max - 0.04).abs() < 1e-7);
    assert!(Params::from_spacing(0.0).is_err());
    assert!(Params::from_spacing(f32::INFINITY).is_err());
}

#[test]
fn an_error_prints_the_value_as_it_was_given() {
    let p = Params {
        radius_min: 0.05,
        radius_max: 0.04,
        ..Params::default()
    };
    let e = p.validate().unwrap_err();
    assert_eq!(e.field, "radius_max");
    let text = alloc::string::ToString::to_string(&e);
    assert!(text.contains("= 0.04:"), "{text}");
}

#[test]
fn named_values_apply_in_a_fixed_order_and_reach_their_fields() {
    use named::{NAMED, Value};
    // `two_d` sets the 2D thresholds first, whatever the list's order: a
    // threshold given before it stays.
    let a = Params::default()
        .with_named(&[
            ("emit_water_above_min", Value::Number(3.0)),
            ("two_d", Value::Flag(true)),
        ])
        .unwrap();
    assert_eq!(a.dimension, Dimension::Two);
    assert_eq!(a.emit_water_above_min, 3);
    assert_eq!(a.isolated_dry_min, 7);
    // Log-normal radii: the missing median follows from the radii, given
    // after or before.
    let b = Params::default()
        .with_named(&[
            ("radius_sigma", Value::Number(0.25)),
            ("radius_min", Value::Number(0.01)),
            ("radius_max", Value::Number(0.04)),
        ])
        .unwrap();
    assert_eq!(
        b.radius_distribution,
        RadiusDistribution::LogNormal {
            median: crate::math::sqrt_f32(0.01 * 0.04),
            sigma: 0.25
        }
    );
    // Every name changes what it names (a value unlike the default's).
    for entry in NAMED {
        let value = match entry.kind {
            named::Kind::Number => Value::Number(3.0),
            named::Kind::Flag => Value::Flag(
                entry.name != "separate"
                    && entry.name != "walls_are_water"
                    && entry.name != "burst_in_surface_water"
                    && entry.name != "contact"
                    && entry.name != "escape",
            ),
            named::Kind::Choice => Value::Text(entry.choices.last().unwrap()),
            named::Kind::Vector => Value::Vector([1.0, 2.0, 3.0]),
        };
        let p = Params::default()
            .with_named(&[(entry.name, value)])
            .unwrap();
        assert_ne!(p, Params::default(), "{} changed nothing", entry.name);
    }
    // Errors: unknown names (with the nearest), wrong kinds, bad words, counts.
    let e = Params::default().with_named(&[("radius_mni", Value::Number(1.0))]);
    assert_eq!(
        e.unwrap_err().to_string(),
        "unknown parameter `radius_mni` (did you mean `radius_min`?)"
    );
    let e = Params::default().with_named(&[("merge", Value::Number(1.0))]);
    assert_eq!(
        e.unwrap_err().to_string(),
        "parameter `merge` takes true or false"
    );
    let e = Params::default().with_named(&[("up", Value::Text("x"))]);
    assert_eq!(
        e.unwrap_err().to_string(),
        "parameter `up` takes one of y, z, not \"x\""
    );
    for bad in [-1.0, 2.5, f64::NAN] {
        assert!(
            Params::default()
                .with_named(&[("seed", Value::Number(bad))])
                .is_err()
        );
    }
}
