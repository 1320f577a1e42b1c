//! The Python module `aerate` (`pip install ./python`): the engine over
//! numpy arrays (`BubbleSim`), every file format (`read`, `write`), and
//! `aerate run` as a function (`run`, with a progress callback).
//!
//! Parameters go by the names of `aerate run`'s TOML keys
//! ([`aerate_core::named`] for the engine, [`aerate::settings`] for a run),
//! so the CLI, the config file, C and Python share one list, one set of
//! defaults and one validation. Errors become `ValueError` (a bad
//! parameter, a bad array), `OSError` (files), `aerate.Interrupted` (a run
//! stopped, a `RuntimeError`) or `RuntimeError`, with the engine's message;
//! likely slips are `aerate.AerateWarning`s through Python's `warnings`.

use std::path::PathBuf;

use aerate::io::{self, Format, PointCloud, Values};
use aerate_core::named::{self, Kind, OwnedValue, Value};
use aerate_core::{Aabb, BubbleSim, Params, StatValue, Vec3, WaterFrame};
use numpy::{
    PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

mod run_py;
use run_py::{run_error, settings_of_kwargs};

/// A Python value as the kind `name` takes (a `ValueError` naming it when
/// it is not of that kind; unknown names pass, for `with_named` to name
/// with its suggestion).
fn owned(name: &str, v: &Bound<'_, PyAny>) -> PyResult<OwnedValue> {
    let Ok(param) = named::lookup(name) else {
        // Any placeholder: `with_named` refuses the name first.
        return Ok(OwnedValue::Number(0.0));
    };
    let wrong = |what: &str| PyValueError::new_err(format!("parameter `{name}` takes {what}"));
    let number = |v: &Bound<'_, PyAny>| -> PyResult<f64> {
        if v.is_instance_of::<PyBool>()
            || !(v.is_instance_of::<PyFloat>()
                || v.is_instance_of::<PyInt>()
                || v.hasattr("__float__")?)
        {
            return Err(wrong("a number"));
        }
        v.extract::<f64>().map_err(|_| wrong("a number"))
    };
    Ok(match param.kind {
        Kind::Number => OwnedValue::Number(number(v)?),
        Kind::Flag => {
            if !v.is_instance_of::<PyBool>() {
                return Err(wrong("True or False"));
            }
            OwnedValue::Flag(v.extract::<bool>()?)
        }
        Kind::Choice => {
            if !v.is_instance_of::<PyString>() {
                return Err(wrong("a string"));
            }
            OwnedValue::Text(v.extract::<String>()?)
        }
        Kind::Vector => {
            let items: Vec<Bound<'_, PyAny>> = v
                .try_iter()
                .map_err(|_| wrong("three numbers"))?
                .collect::<PyResult<_>>()?;
            if items.len() != 3 {
                return Err(wrong("three numbers"));
            }
            let mut out = [0.0; 3];
            for (o, item) in out.iter_mut().zip(&items) {
                *o = number(item).map_err(|_| wrong("three numbers"))?;
            }
            OwnedValue::Vector(out)
        }
    })
}

/// Two corners, ((x0, y0, z0), (x1, y1, z1)), as the container.
fn bounds_of(v: &Bound<'_, PyAny>) -> PyResult<Aabb> {
    let wrong = || {
        PyValueError::new_err("parameter `bounds` takes two corners, ((x0, y0, z0), (x1, y1, z1))")
    };
    let corners: Vec<[f32; 3]> = v
        .try_iter()
        .map_err(|_| wrong())?
        .map(|c| c.and_then(|c| c.extract::<[f32; 3]>()))
        .collect::<PyResult<_>>()
        .map_err(|_| wrong())?;
    match corners.as_slice() {
        [lo, hi] => {
            if let Some(axis) = (0..3).find(|&a| lo[a] > hi[a]) {
                return Err(PyValueError::new_err(format!(
                    "parameter `bounds`: the first corner must be the low one, but on {} it is {} against {} (give ((x0, y0, z0), (x1, y1, z1)) with x0 <= x1...)",
                    ["x", "y", "z"][axis],
                    lo[axis],
                    hi[axis]
                )));
            }
            Ok(Aabb::new(Vec3::from_array(*lo), Vec3::from_array(*hi)))
        }
        _ => Err(wrong()),
    }
}

/// `positions` as the engine's points: a C-contiguous `float32` `(N, 3)`
/// array is borrowed as it is; anything else numpy can turn into one
/// (float64, a list, a strided view) is converted first.
fn points_array<'py>(
    py: Python<'py>,
    what: &str,
    v: &Bound<'py, PyAny>,
) -> PyResult<PyReadonlyArray2<'py, f32>> {
    if v.is_none() {
        return Err(PyValueError::new_err(format!(
            "`{what}` is None: give an (N, 3) array (a cache without velocities: aerate run's derive_velocity=True works them out from the positions)"
        )));
    }
    let arr = match v.extract::<PyReadonlyArray2<'py, f32>>() {
        Ok(a) if a.is_c_contiguous() => a,
        _ => {
            let np = py.import("numpy")?;
            let converted = np
                .call_method1("ascontiguousarray", (v, "float32"))
                .map_err(|e| PyValueError::new_err(format!("`{what}`: {e}")))?;
            converted
                .extract::<PyReadonlyArray2<'py, f32>>()
                .map_err(|_| {
                    PyValueError::new_err(format!(
                        "`{what}` must be an (N, 3) array of numbers, not {}-dimensional",
                        converted
                            .getattr("ndim")
                            .and_then(|d| d.extract::<usize>())
                            .unwrap_or(0)
                    ))
                })?
        }
    };
    if arr.shape()[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "`{what}` must be an (N, 3) array, not {:?}",
            arr.shape()
        )));
    }
    Ok(arr)
}

/// The flat floats of a contiguous `(N, 3)` array as points.
fn as_vec3<'a>(a: &'a PyReadonlyArray2<'_, f32>) -> PyResult<&'a [Vec3]> {
    let flat = a
        .as_slice()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(bytemuck::cast_slice(flat))
}

/// The step's statistics as a dict (the names of `aerate_core::StepStats`,
/// from its field list): counts as ints, flags as bools, volumes (m^3) as
/// floats.
fn stats_dict<'py>(py: Python<'py>, s: &aerate_core::StepStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, value) in s.fields() {
        match value {
            StatValue::Count(n) => d.set_item(name, n)?,
            StatValue::Flag(b) => d.set_item(name, b)?,
            StatValue::Volume(v) => d.set_item(name, v)?,
        }
    }
    Ok(d)
}

pyo3::create_exception!(
    aerate,
    AerateWarning,
    pyo3::exceptions::PyUserWarning,
    "What aerate warns about: a setting that is likely a slip (a frame rate given as dt, no spacing given)."
);

pyo3::create_exception!(
    aerate,
    Interrupted,
    PyRuntimeError,
    "A run stopped by its progress callback, Ctrl-C or SIGTERM: every frame up to it is written whole, and resume=True continues."
);

/// Issues `message` as an [`AerateWarning`] through Python's `warnings`
/// (so `warnings.catch_warnings` and filters see it), pointing at the
/// caller's line.
pub(crate) fn warn(py: Python<'_>, message: &str) -> PyResult<()> {
    let category = py.get_type::<AerateWarning>();
    let text = std::ffi::CString::new(message).unwrap_or_default();
    PyErr::warn(py, &category, &text, 1)
}

/// `(N, 3)` float32 array of points.
fn vec3_array<'py>(py: Python<'py>, v: &[Vec3]) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let flat: Vec<f32> = bytemuck::cast_slice::<Vec3, f32>(v).to_vec();
    PyArray1::from_vec(py, flat).reshape([v.len(), 3])
}

/// The engine: water in, bubbles out, one step a frame (live mode).
///
/// `BubbleSim(spacing=None, *, bounds=None, **params)`: `spacing` is the
/// water's particle spacing in metres; the defaults follow from it as in
/// `aerate run` (cell of two spacings, radii a quarter to one spacing, the
/// particle radius half of one). `params` are `aerate run`'s TOML keys for
/// the engine (`aerate config` lists them, `aerate.PARAMETERS` too), in
/// metres and seconds; `bounds` the container's two corners. A bad value
/// raises `ValueError` naming the field.
#[pyclass(module = "aerate", name = "BubbleSim")]
struct PyBubbleSim {
    sim: BubbleSim,
}

#[pymethods]
impl PyBubbleSim {
    #[new]
    #[pyo3(signature = (spacing=None, *, bounds=None, **params))]
    fn new(
        py: Python<'_>,
        spacing: Option<f32>,
        bounds: Option<&Bound<'_, PyAny>>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let base = match spacing {
            None => Params::default(),
            Some(s) => Params::from_spacing(s).map_err(|e| PyValueError::new_err(e.to_string()))?,
        };
        let cell_given = params.is_some_and(|p| p.contains("cell_size").unwrap_or(false));
        if spacing.is_none() && !cell_given {
            warn(
                py,
                "BubbleSim() with no spacing: the engine's defaults are a 0.1 m cell and radii of 12.5 to 50 mm, right for water sampled at 5 cm; give the water's particle spacing in metres, BubbleSim(0.02), or cell_size=",
            )?;
        }
        let mut given: Vec<(String, OwnedValue)> = Vec::new();
        if let Some(params) = params {
            for (k, v) in params.iter() {
                let name: String = k.extract()?;
                let value = owned(&name, &v)?;
                given.push((name, value));
            }
        }
        let values: Vec<(&str, Value<'_>)> =
            given.iter().map(|(n, v)| (n.as_str(), v.value())).collect();
        let mut p = base
            .with_named(&values)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if let Some(b) = bounds.filter(|b| !b.is_none()) {
            p.bounds = Some(bounds_of(b)?);
        }
        let sim = BubbleSim::new(p).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { sim })
    }

    /// A simulation with the parameters `aerate run` would choose for a
    /// cache: `settings` are its TOML keys (`input` required, `frames`,
    /// `fps`, the engine's keys...); the spacing is measured and the bounds
    /// sampled from the input's frames as the run does. Stepping the same
    /// frames (in metres, each with `dt` the frames since the last one over
    /// `fps`: `4 / 24` for a cache of every 4th frame at 24 fps) then gives
    /// the run's bubbles.
    #[staticmethod]
    #[pyo3(signature = (**settings))]
    fn for_cache(py: Python<'_>, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let settings = settings_of_kwargs(settings)?;
        let params = py
            .detach(|| aerate::run::planned_params(&settings))
            .map_err(run_error)?;
        let sim = BubbleSim::new(params).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { sim })
    }

    /// Steps the engine over one frame of water: `positions` and
    /// `velocities` are `(N, 3)` arrays (m, m/s; float32 C-contiguous
    /// arrays are read in place, others converted), `dt` the time since the
    /// last frame (s). Returns the step's statistics as a dict.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        positions: &Bound<'py, PyAny>,
        velocities: &Bound<'py, PyAny>,
        dt: f32,
    ) -> PyResult<Bound<'py, PyDict>> {
        if dt > 1.0 {
            warn(
                py,
                &format!(
                    "step(..., dt={dt}): dt is the time since the last frame in seconds (1 / 24 at 24 fps), and {dt} s is over a second; a frame rate given as dt?"
                ),
            )?;
        }
        let p = points_array(py, "positions", positions)?;
        let v = points_array(py, "velocities", velocities)?;
        let (ps, vs) = (as_vec3(&p)?, as_vec3(&v)?);
        let frame =
            WaterFrame::try_new(ps, vs).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let sim = &mut self.sim;
        let stats = py
            .detach(|| sim.step(&frame, dt))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        stats_dict(py, &stats)
    }

    /// The bubbles (and foam points) alive, as numpy arrays: `position` and
    /// `velocity` `(N, 3)` float32 (m, m/s), `radius` and `age` float32
    /// (m, s), `id` uint64 (stable over the run), `type` uint8 (0 a bubble,
    /// 1 a foam point).
    fn bubbles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = self.sim.bubbles();
        let d = PyDict::new(py);
        d.set_item("position", vec3_array(py, b.positions())?)?;
        d.set_item("velocity", vec3_array(py, b.velocities())?)?;
        d.set_item("radius", PyArray1::from_slice(py, b.radii()))?;
        d.set_item("id", PyArray1::from_slice(py, b.ids()))?;
        d.set_item("age", PyArray1::from_slice(py, b.ages()))?;
        let types: Vec<u8> = b.foams().iter().map(|&f| u8::from(f)).collect();
        d.set_item("type", PyArray1::from_vec(py, types))?;
        Ok(d)
    }

    /// Writes the bubbles to `path` (the format by its extension) with the
    /// attributes `aerate run` writes (BGEO `v` `pscale` `id` `age` `type`;
    /// PDC `velocity` `radiusPP` `particleId`; others `velocity` `radius`
    /// `id` `age` `type`; USD `velocities` `widths` `ids`), atomically. A
    /// `.usda` stage says the engine's up axis, metres, `fps` frames per
    /// second and the steps taken as its time code.
    #[pyo3(signature = (path, *, ascii=false, big_endian=false, fps=24.0))]
    fn write(&self, path: PathBuf, ascii: bool, big_endian: bool, fps: f64) -> PyResult<()> {
        let format = output_format(&path, ascii, big_endian)?;
        let cloud = aerate::water::bubble_cloud(self.sim.bubbles(), format, 1.0);
        let mut encoder = io::Encoder::default();
        encoder.set_stage(io::usd::Stage {
            z_up: self.sim.params().up == aerate_core::UpAxis::Z,
            meters_per_unit: 1.0,
            fps,
            frame: i64::try_from(self.sim.frame()).unwrap_or(i64::MAX),
        });
        io::write_with(&mut encoder, &path, format, &cloud)
            .map_err(|e| PyOSError::new_err(e.to_string()))
    }

    /// Bubbles alive.
    fn __len__(&self) -> usize {
        self.sim.bubbles().len()
    }

    /// Steps taken so far.
    #[getter]
    fn frame(&self) -> u64 {
        self.sim.frame()
    }

    /// Forgets every bubble and starts again at step 0 (the parameters
    /// stay).
    fn reset(&mut self) {
        self.sim.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "BubbleSim(cell_size={}, bubbles={}, frame={})",
            self.sim.params().cell_size,
            self.sim.bubbles().len(),
            self.sim.frame()
        )
    }
}

/// The format for writing `path`, or a `ValueError` listing the extensions.
fn output_format(path: &std::path::Path, ascii: bool, big_endian: bool) -> PyResult<Format> {
    Format::for_output(path, ascii, big_endian).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{}: no format for this extension (use one of {})",
            path.display(),
            io::EXTENSION_LIST
        ))
    })
}

/// Names a radius attribute goes by (Houdini `pscale`, Maya `radiusPP`).
const RADIUS_NAMES: [&str; 3] = ["pscale", "radius", "radiusPP"];

/// The attributes of `cloud` that the canonical names take, and under
/// which: the velocity (a vector under any of `aerate run`'s names, or
/// split `vx vy vz` columns joined), the id, the radius.
fn canonical_names(cloud: &PointCloud) -> Vec<(&'static str, Vec<String>)> {
    use aerate::water::{ID_NAMES, SPLIT_VELOCITY_NAMES, VELOCITY_NAMES};
    let has = |n: &str, c: usize| cloud.attribute(n).is_some_and(|a| a.components == c);
    let mut out = Vec::new();
    if let Some(n) = VELOCITY_NAMES.iter().find(|n| has(n, 3)) {
        out.push(("velocity", vec![(*n).to_owned()]));
    } else if let Some((x, y, z)) = SPLIT_VELOCITY_NAMES
        .iter()
        .find(|(x, y, z)| has(x, 1) && has(y, 1) && has(z, 1))
    {
        out.push((
            "velocity",
            vec![(*x).to_owned(), (*y).to_owned(), (*z).to_owned()],
        ));
    }
    if aerate::water::ids_of(cloud).is_some()
        && let Some(n) = ID_NAMES.iter().find(|n| has(n, 1))
    {
        out.push(("id", vec![(*n).to_owned()]));
    }
    if let Some(n) = RADIUS_NAMES.iter().find(|n| has(n, 1)) {
        out.push(("radius", vec![(*n).to_owned()]));
    }
    out
}

/// Reads a particle file (BGEO, VTK, PLY, PDC, RealFlow BIN, CSV/XYZ, by
/// its extension or contents) into a dict, under the names of
/// `BubbleSim.bubbles()` whatever the file calls them: `position` `(N, 3)`
/// float32; `velocity` `(N, 3)` float32 (`v`, `velocity`, `vel`..., or
/// `vx vy vz` columns joined); `id` uint64 (`id`, `particleId`...);
/// `radius` float32 (`pscale`, `radiusPP`); `age` float32 and `type` uint8
/// when there; every other attribute by its name in the file, float32 or
/// int64, `(N,)` for one component, `(N, C)` for more. `raw=True` gives
/// every attribute under the file's own name and type.
#[pyfunction]
#[pyo3(signature = (path, *, raw=false))]
fn read<'py>(py: Python<'py>, path: PathBuf, raw: bool) -> PyResult<Bound<'py, PyDict>> {
    let (_, mut cloud) = py
        .detach(|| io::read(&path))
        .map_err(|e| PyOSError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    let n = cloud.len();
    let flat: Vec<f32> = cloud.positions.iter().flatten().copied().collect();
    d.set_item("position", PyArray1::from_vec(py, flat).reshape([n, 3])?)?;
    if !raw {
        for (name, from) in canonical_names(&cloud) {
            match name {
                "velocity" => {
                    let v = aerate::water::velocity_of(&cloud).unwrap_or_default();
                    let flat: Vec<f32> = v.into_iter().flatten().collect();
                    d.set_item(name, PyArray1::from_vec(py, flat).reshape([n, 3])?)?;
                }
                "id" => {
                    let ids = aerate::water::ids_of(&cloud).unwrap_or_default();
                    d.set_item(name, PyArray1::from_vec(py, ids))?;
                }
                _ => {
                    let a = cloud.attribute(&from[0]).expect("found above");
                    let r: Vec<f32> = match &a.values {
                        Values::Float(v) => v.clone(),
                        Values::Int(v) => v.iter().map(|&x| x as f32).collect(),
                    };
                    d.set_item(name, PyArray1::from_vec(py, r))?;
                }
            }
            cloud.attributes.retain(|a| !from.contains(&a.name));
        }
        // `type` as `BubbleSim.bubbles()` gives it: uint8.
        if let Some(k) = cloud
            .attributes
            .iter()
            .position(|a| a.name == "type" && a.components == 1)
        {
            let a = cloud.attributes.remove(k);
            let t: Vec<u8> = match a.values {
                Values::Float(v) => v.iter().map(|&x| x as u8).collect(),
                Values::Int(v) => v.iter().map(|&x| x as u8).collect(),
            };
            d.set_item("type", PyArray1::from_vec(py, t))?;
        }
    }
    for a in cloud.attributes {
        let shape: Vec<usize> = if a.components == 1 {
            vec![n]
        } else {
            vec![n, a.components]
        };
        let arr: Bound<'py, PyAny> = match a.values {
            Values::Float(v) => PyArray1::from_vec(py, v).reshape(shape)?.into_any(),
            Values::Int(v) => PyArray1::from_vec(py, v).reshape(shape)?.into_any(),
        };
        d.set_item(a.name, arr)?;
    }
    Ok(d)
}

/// Writes points to a particle file, atomically (a temporary file renamed
/// over `path`, so a crash leaves no half-written file). `points` maps
/// names to arrays: `position` `(N, 3)` is required; every other entry is
/// written as an attribute of that name (`(N,)` or `(N, C)`; integer
/// arrays as integers, others as float32). The format follows the
/// extension; `ascii` and `big_endian` choose those variants where a
/// format has them (PLY, VTK).
#[pyfunction]
#[pyo3(signature = (path, points, *, ascii=false, big_endian=false))]
fn write(
    py: Python<'_>,
    path: PathBuf,
    points: &Bound<'_, PyDict>,
    ascii: bool,
    big_endian: bool,
) -> PyResult<()> {
    let format = output_format(&path, ascii, big_endian)?;
    let np = py.import("numpy")?;
    let Some(pos) = points.get_item("position")? else {
        return Err(PyValueError::new_err(
            "`points` needs a `position` entry, an (N, 3) array",
        ));
    };
    let pos = points_array(py, "position", &pos)?;
    let n = pos.shape()[0];
    let mut cloud = PointCloud {
        positions: bytemuck::cast_slice::<f32, [f32; 3]>(
            pos.as_slice()
                .map_err(|e| PyValueError::new_err(e.to_string()))?,
        )
        .to_vec(),
        attributes: Vec::new(),
    };
    for (k, v) in points.iter() {
        let name: String = k.extract()?;
        if name == "position" {
            continue;
        }
        let arr = np.call_method1("asarray", (&v,))?;
        let ndim: usize = arr.getattr("ndim")?.extract()?;
        let len: usize = arr
            .getattr("shape")?
            .get_item(0)
            .and_then(|x| x.extract())
            .unwrap_or(0);
        if !(ndim == 1 || ndim == 2) || len != n {
            return Err(PyValueError::new_err(format!(
                "attribute `{name}` must be an ({n},) or ({n}, C) array"
            )));
        }
        let components = if ndim == 1 {
            1
        } else {
            arr.getattr("shape")?.get_item(1)?.extract()?
        };
        let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
        if kind == "i" || kind == "u" || kind == "b" {
            let a = np.call_method1("ascontiguousarray", (&arr, "int64"))?;
            let a: Bound<'_, PyArrayDyn<i64>> = a.extract()?;
            cloud.push_int(
                &name,
                components,
                a.readonly()
                    .as_slice()
                    .map_err(|e| PyValueError::new_err(e.to_string()))?
                    .to_vec(),
            );
        } else {
            let a = np
                .call_method1("ascontiguousarray", (&arr, "float32"))
                .map_err(|e| PyValueError::new_err(format!("attribute `{name}`: {e}")))?;
            let a: Bound<'_, PyArrayDyn<f32>> = a.extract()?;
            cloud.push_float(
                &name,
                components,
                a.readonly()
                    .as_slice()
                    .map_err(|e| PyValueError::new_err(e.to_string()))?
                    .to_vec(),
            );
        }
    }
    py.detach(|| io::write(&path, format, &cloud))
        .map_err(|e| PyOSError::new_err(e.to_string()))
}

/// The engine's parameter names and kinds (`number`, `flag`, `choice`,
/// `vector`), with the words a choice takes.
fn parameters(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for p in named::NAMED {
        let kind = match p.kind {
            Kind::Number => "number",
            Kind::Flag => "flag",
            Kind::Choice => "choice",
            Kind::Vector => "vector",
        };
        let choices: Vec<&str> = p.choices.to_vec();
        d.set_item(p.name, (kind, choices))?;
    }
    Ok(d)
}

/// aerate: air bubbles for particle liquid simulations.
#[pymodule]
#[pyo3(name = "aerate")]
fn aerate_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBubbleSim>()?;
    m.add("AerateWarning", m.py().get_type::<AerateWarning>())?;
    m.add("Interrupted", m.py().get_type::<Interrupted>())?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(write, m)?)?;
    m.add_function(wrap_pyfunction!(run_py::run, m)?)?;
    m.add("PARAMETERS", parameters(m.py())?)?;
    m.add("EXTENSIONS", io::EXTENSION_LIST)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
