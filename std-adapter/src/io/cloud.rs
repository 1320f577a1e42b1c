//! The in-memory point cloud every reader returns and every writer takes:
//! positions plus named attributes, float or integer, with their component
//! count.

use super::EncodeError;

/// Values of one attribute, all particles, components interleaved.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// 32-bit floats.
    Float(Vec<f32>),
    /// Integers (stored as i64 whatever the file's width).
    Int(Vec<i64>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::Float(v) => v.len(),
            Values::Int(v) => v.len(),
        }
    }

    /// The type name, for `inspect`.
    #[must_use]
    pub fn type_name(&self) -> &'static str {
        match self {
            Values::Float(_) => "float",
            Values::Int(_) => "int",
        }
    }
}

/// One named per-particle attribute.
#[derive(Clone, Debug, PartialEq)]
pub struct Attribute {
    /// The name as stored in the file.
    pub name: String,
    /// Components per particle (3 for a vector).
    pub components: usize,
    /// `len * components` values.
    pub values: Values,
}

/// The particles of one file: positions plus any other attributes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// Positions (m).
    pub positions: Vec<[f32; 3]>,
    /// Every other attribute, in file order.
    pub attributes: Vec<Attribute>,
}

impl PointCloud {
    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The attribute called `name`, if any.
    #[must_use]
    pub fn attribute(&self, name: &str) -> Option<&Attribute> {
        self.attributes.iter().find(|a| a.name == name)
    }

    /// Adds a float attribute (`values.len()` must be `len * components`).
    pub fn push_float(&mut self, name: &str, components: usize, values: Vec<f32>) {
        debug_assert_eq!(values.len(), self.len() * components);
        self.attributes.push(Attribute {
            name: name.to_owned(),
            components,
            values: Values::Float(values),
        });
    }

    /// Adds an integer attribute.
    pub fn push_int(&mut self, name: &str, components: usize, values: Vec<i64>) {
        debug_assert_eq!(values.len(), self.len() * components);
        self.attributes.push(Attribute {
            name: name.to_owned(),
            components,
            values: Values::Int(values),
        });
    }

    /// Checks that every attribute has `len * components` values.
    ///
    /// # Errors
    /// The first attribute whose length is wrong.
    pub fn check(&self) -> Result<(), EncodeError> {
        for a in &self.attributes {
            if a.values.len() != a.components * self.len() {
                return Err(EncodeError::Length {
                    attribute: a.name.clone(),
                    values: a.values.len(),
                    points: self.len(),
                    components: a.components,
                });
            }
        }
        Ok(())
    }

    /// Float vector attribute with 3 components under any of `names`.
    #[must_use]
    pub fn vec3(&self, names: &[&str]) -> Option<(&str, Vec<[f32; 3]>)> {
        for n in names {
            if let Some(a) = self.attribute(n)
                && a.components == 3
            {
                let v: Vec<[f32; 3]> = match &a.values {
                    Values::Float(f) => f.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
                    Values::Int(i) => i
                        .chunks_exact(3)
                        .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32])
                        .collect(),
                };
                return Some((&a.name, v));
            }
        }
        None
    }

    /// Three scalar attributes (`vx`, `vy`, `vz` style) combined.
    #[must_use]
    pub fn vec3_split(&self, x: &str, y: &str, z: &str) -> Option<Vec<[f32; 3]>> {
        let get = |n: &str| -> Option<Vec<f32>> {
            let a = self.attribute(n)?;
            (a.components == 1).then(|| match &a.values {
                Values::Float(f) => f.clone(),
                Values::Int(i) => i.iter().map(|&v| v as f32).collect(),
            })
        };
        let (a, b, c) = (get(x)?, get(y)?, get(z)?);
        Some(
            a.into_iter()
                .zip(b)
                .zip(c)
                .map(|((a, b), c)| [a, b, c])
                .collect(),
        )
    }

    /// Integer scalar attribute under any of `names`.
    #[must_use]
    pub fn ints(&self, names: &[&str]) -> Option<(&str, &[i64])> {
        for n in names {
            if let Some(a) = self.attribute(n)
                && a.components == 1
                && let Values::Int(v) = &a.values
            {
                return Some((&a.name, v));
            }
        }
        None
    }
}

/// Column or property names of an attribute's components in flat formats
/// (PLY, CSV): `velocity` becomes `vx vy vz`, `normal` becomes `nx ny nz`,
/// another 3-vector `name_x name_y name_z`, other widths `name_0 ...`.
#[must_use]
pub fn component_names(a: &Attribute) -> Vec<String> {
    if a.components == 1 {
        return vec![a.name.clone()];
    }
    let prefix = match a.name.as_str() {
        "velocity" | "v" | "vel" => "v",
        "normal" | "N" => "n",
        other => other,
    };
    if a.components == 3 {
        let sep = if prefix.len() == 1 { "" } else { "_" };
        return ["x", "y", "z"]
            .iter()
            .map(|c| format!("{prefix}{sep}{c}"))
            .collect();
    }
    (0..a.components).map(|i| format!("{prefix}_{i}")).collect()
}

/// A cloud from per-column f64 values (text tables, PLY vertices): the
/// columns at `xyz` are the positions, every other column a scalar
/// attribute named by `columns` (name, stored as float). Its vectors come
/// from `spare` where it has them, and the columns go back to it.
pub(crate) fn cloud_from_columns(
    cols: Vec<Vec<f64>>,
    columns: &[(String, bool)],
    xyz: [usize; 3],
    spare: &mut super::Spare,
) -> PointCloud {
    let [ix, iy, iz] = xyz;
    let n = cols.first().map_or(0, Vec::len);
    let mut positions = spare.points(n);
    positions.extend(
        cols[ix]
            .iter()
            .zip(&cols[iy])
            .zip(&cols[iz])
            .map(|((&x, &y), &z)| [x as f32, y as f32, z as f32]),
    );
    let mut cloud = PointCloud {
        positions,
        attributes: Vec::new(),
    };
    for (k, (col, (name, float))) in cols.into_iter().zip(columns).enumerate() {
        if !xyz.contains(&k) {
            let values = if *float {
                let mut v = spare.floats(col.len());
                v.extend(col.iter().map(|&x| x as f32));
                Values::Float(v)
            } else {
                let mut v = spare.ints(col.len());
                v.extend(col.iter().map(|&x| x as i64));
                Values::Int(v)
            };
            cloud.attributes.push(Attribute {
                name: name.clone(),
                components: 1,
                values,
            });
        }
        spare.give_doubles(col);
    }
    cloud
}
