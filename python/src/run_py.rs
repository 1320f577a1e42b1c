//! `aerate.run`: the command line's `aerate run` from Python, with its
//! settings as keyword arguments and a progress callback.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use aerate::run::{Progress, RunArgs, RunError, Tick};
use aerate::settings::Settings;
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// A Python value as a TOML value of a config file (numbers, booleans,
/// strings; a sequence of numbers as the file's `x,y,z` text).
fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(p) = v.extract::<PathBuf>() {
        return Ok(toml::Value::String(p.to_string_lossy().into_owned()));
    }
    if let Ok(items) = v.try_iter() {
        let mut parts = Vec::new();
        for item in items {
            let item = item?;
            // Corners ((x0, y0, z0), (x1, y1, z1)) flatten.
            if let Ok(inner) = item.extract::<Vec<f64>>() {
                parts.extend(inner.iter().map(f64::to_string));
            } else {
                parts.push(
                    item.extract::<f64>()
                        .map_err(|_| {
                            PyValueError::new_err(format!("setting `{key}`: numbers expected"))
                        })?
                        .to_string(),
                );
            }
        }
        return Ok(toml::Value::String(parts.join(",")));
    }
    Err(PyTypeError::new_err(format!(
        "setting `{key}`: a number, bool, string or sequence of numbers expected"
    )))
}

/// `aerate run`'s settings from keyword arguments (its TOML keys).
pub(crate) fn settings_of_kwargs(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut table = toml::Table::new();
    if let Some(s) = settings {
        for (k, v) in s.iter() {
            let key: String = k.extract()?;
            let value = toml_value(&key, &v)?;
            table.insert(key, value);
        }
    }
    Settings::from_table(&table).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Runs `aerate run` over a frame sequence: the same plan, outputs and
/// bytes as the command line. `settings` are its TOML keys (`input`,
/// `output`, `frames`, `fps`, the engine's parameters...); `config` a TOML
/// file under them; `resume` continues a stopped run; `overwrite` removes
/// the output pattern's files first (a run refuses a pattern that holds
/// frames it would not write). `progress(tick)` is
/// called after each frame with a dict (`frame`, `done`, `total`, `alive`,
/// `emitted`); returning `False` or raising stops the run there (every
/// frame up to it written whole; `resume=True` continues), and so does
/// Ctrl-C. `quiet=False` prints the command line's report and progress
/// bar. Returns the run's totals as a dict.
#[pyfunction]
#[pyo3(signature = (*, config=None, resume=false, overwrite=false, progress=None, quiet=true, **settings))]
pub(crate) fn run<'py>(
    py: Python<'py>,
    config: Option<PathBuf>,
    resume: bool,
    overwrite: bool,
    progress: Option<Py<PyAny>>,
    quiet: bool,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(p) = &progress
        && !p.bind(py).is_callable()
    {
        let kind = p.bind(py).get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "progress must be callable (a function of the tick dict), not {kind}"
        )));
    }
    let settings = settings_of_kwargs(settings)?;
    let failure: Arc<Mutex<Option<PyErr>>> = Arc::default();
    let hook = {
        let failure = Arc::clone(&failure);
        Progress(Arc::new(move |t: &Tick| {
            Python::attach(|py| {
                let result = py.check_signals().and_then(|()| match &progress {
                    None => Ok(true),
                    Some(cb) => {
                        let d = PyDict::new(py);
                        d.set_item("frame", t.frame)?;
                        d.set_item("done", t.done)?;
                        d.set_item("total", t.total)?;
                        d.set_item("alive", t.alive)?;
                        d.set_item("emitted", t.emitted)?;
                        let r = cb.call1(py, (d,))?;
                        // None (a callback that returns nothing) goes on.
                        Ok(r.is_none(py) || r.is_truthy(py)?)
                    }
                });
                match result {
                    Ok(go_on) => go_on,
                    Err(e) => {
                        if let Ok(mut f) = failure.lock() {
                            *f = Some(e);
                        }
                        false
                    }
                }
            })
        }))
    };
    let args = RunArgs {
        settings,
        config,
        resume,
        overwrite,
        quiet,
        progress: Some(hook),
    };
    let (result, lines) = py.detach(|| aerate::run::notes::collecting(|| aerate::run::run(&args)));
    // The run's warnings and notes, each with its hints, in Python's names,
    // through Python's `warnings` (also when the run failed after them).
    let said = warnings_of(&lines);
    for w in &said {
        crate::warn(py, w)?;
    }
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    let totals = match result {
        Ok(t) => t,
        Err(e @ RunError::Interrupted { .. }) => {
            return Err(crate::Interrupted::new_err(e.to_string()));
        }
        Err(e) => return Err(run_error(e)),
    };
    let d = PyDict::new(py);
    for (name, value) in totals.fields() {
        d.set_item(name, value)?;
    }
    d.set_item("warnings", said)?;
    Ok(d)
}

/// Settings whose values are words: a hint's `--up z` is `up="z"`.
const WORD_VALUED: [&str; 9] = [
    "up",
    "entrainment",
    "emission",
    "surface",
    "radius_distribution",
    "motion",
    "purity",
    "shape",
    "dimension",
];

/// A run's lines grouped into warnings (a `warning:` or `note:` line and
/// the hints after it), the command line's flags in Python's keywords:
/// `--max-bubbles 5` is `max_bubbles=5`, `--up z` is `up="z"`, a flag
/// alone is `fps=`.
fn warnings_of(lines: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in lines {
        let text = python_names(line);
        match out.last_mut() {
            Some(last) if line.starts_with("  ") => {
                last.push('\n');
                last.push_str(&text);
            }
            _ => out.push(text),
        }
    }
    out
}

/// `text` with each `--flag [value]` as Python's `flag=value`.
fn python_names(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(k) = rest.find("--") {
        let after = &rest[k + 2..];
        let len = after
            .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
            .unwrap_or(after.len());
        if len == 0 || !after.starts_with(|c: char| c.is_ascii_lowercase()) {
            out.push_str(&rest[..k + 2]);
            rest = after;
            continue;
        }
        out.push_str(&rest[..k]);
        let name = after[..len].replace('-', "_");
        out.push_str(&name);
        out.push('=');
        let tail = &after[len..];
        let value = tail.strip_prefix(' ').map(|t| {
            let end = t
                .find(|c: char| c.is_whitespace() || matches!(c, ',' | ';' | ')' | ':'))
                .unwrap_or(t.len());
            (&t[..end], &t[end..])
        });
        rest = match value {
            Some((v, after_value)) if !v.is_empty() && v.parse::<f64>().is_ok() => {
                out.push_str(v);
                after_value
            }
            Some((v, after_value))
                if WORD_VALUED.contains(&name.as_str())
                    && v.chars().all(|c| c.is_ascii_alphanumeric())
                    && !v.is_empty() =>
            {
                out.push('"');
                out.push_str(v);
                out.push('"');
                after_value
            }
            _ => tail,
        };
    }
    out.push_str(rest);
    out
}

/// A run's error as the Python exception of its kind: `OSError` for what
/// the file system refused or holds damaged (input frames, outputs, the
/// output folder, the checkpoint, the stats file), `ValueError` for the
/// settings and the data.
pub(crate) fn run_error(e: RunError) -> PyErr {
    let text = e.to_string();
    match e {
        RunError::Read { .. }
        | RunError::Write { .. }
        | RunError::OutputDir { .. }
        | RunError::NoCheckpoint { .. }
        | RunError::DamagedCheckpoint { .. }
        | RunError::CheckpointVersion { .. }
        | RunError::Checkpoint { .. }
        | RunError::Stats(_) => PyOSError::new_err(text),
        _ => PyValueError::new_err(text),
    }
}
