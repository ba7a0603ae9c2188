//! Conversions between Python data and the core's types, and the mapping of the core's errors
//! to Python exceptions.

use asv_sim::geom::Vec2;
use asv_sim::planners::Method;
use asv_sim::task::Task;
use asv_sim::world::World;
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyMapping, PyString};
use serde_json::Value;

pub(crate) fn to_py(e: asv_sim::Error) -> PyErr {
    match e {
        asv_sim::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Deepest nesting of a settings or scenario document.
pub(crate) const MAX_DEPTH: usize = 32;

/// Converts plain Python data (dicts with string keys, lists, tuples, numpy arrays and scalars,
/// strings, paths, numbers, booleans, `None`) into a JSON value, strictly: a `bool` (Python's or
/// numpy's) stays a boolean, so it is refused where a number is expected; NaN and infinities are
/// refused here, naming the field; integers must fit in 64 bits.
pub(crate) fn to_value(what: &str, path: &str, obj: &Bound<'_, PyAny>, depth: usize) -> PyResult<Value> {
    let field = |p: &str| {
        if p.is_empty() {
            String::new()
        } else {
            format!(" field `{p}`")
        }
    };
    let type_error = |reason: String| PyTypeError::new_err(format!("invalid {what}{}: {reason}", field(path)));
    if depth > MAX_DEPTH {
        return Err(PyValueError::new_err(format!(
            "invalid {what}{}: nested deeper than {MAX_DEPTH} levels",
            field(path)
        )));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    // numpy's bool scalar is no Python bool, and no number either.
    if obj.get_type().name()?.to_str()?.starts_with("bool") {
        return Ok(Value::Bool(obj.is_truthy()?));
    }
    if obj.hasattr("__fspath__")? {
        let path = obj.call_method0("__fspath__")?;
        if let Ok(s) = path.cast::<PyString>() {
            return Ok(Value::String(s.to_str()?.to_owned()));
        }
    }
    if obj.is_instance_of::<PyInt>() || (obj.hasattr("__index__")? && !obj.is_instance_of::<PyFloat>()) {
        let n = obj.call_method0("__index__")?;
        if let Ok(v) = n.extract::<i64>() {
            return Ok(Value::from(v));
        }
        if let Ok(v) = n.extract::<u64>() {
            return Ok(Value::from(v));
        }
        return Err(PyValueError::new_err(format!(
            "invalid {what}{}: the integer {n} does not fit in 64 bits",
            field(path)
        )));
    }
    if obj.is_instance_of::<PyFloat>() || obj.hasattr("__float__")? {
        let v: f64 = obj.extract()?;
        return serde_json::Number::from_f64(v).map(Value::Number).ok_or_else(|| {
            PyValueError::new_err(format!("invalid {what}{} = {v}: must be a finite number", field(path)))
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(m) = obj.cast::<PyMapping>() {
        let mut out = serde_json::Map::new();
        for item in m.items()?.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let Ok(key) = k.extract::<String>() else {
                return Err(type_error(format!("keys must be strings, got {}", k.repr()?)));
            };
            let sub = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            out.insert(key, to_value(what, &sub, &v, depth + 1)?);
        }
        return Ok(Value::Object(out));
    }
    if obj.hasattr("__len__")? && obj.hasattr("__getitem__")? && !obj.hasattr("keys")? {
        let n = obj.len()?;
        let mut out = Vec::with_capacity(n.min(1 << 20));
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_value(what, &format!("{path}[{i}]"), &item?, depth + 1)?);
        }
        return Ok(Value::Array(out));
    }
    Err(type_error(format!(
        "unsupported type {} (expected a dict, list, string, number, bool or None)",
        obj.get_type().name()?
    )))
}

/// Deserialises `obj` into `T`, with errors naming the path of the offending field: a value of
/// the wrong type raises `TypeError`, anything else `ValueError`.
pub(crate) fn depythonize<T: serde::de::DeserializeOwned>(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let value = to_value(what, "", obj, 0)?;
    if !value.is_object() {
        return Err(PyTypeError::new_err(format!(
            "invalid {what}: expected a dict, got {}",
            obj.get_type().name()?
        )));
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = if path == "." {
            format!("invalid {what}: {inner}")
        } else {
            format!("invalid {what} field `{path}`: {inner}")
        };
        if inner.to_string().starts_with("invalid type") {
            PyTypeError::new_err(msg)
        } else {
            PyValueError::new_err(msg)
        }
    })
}

/// The core's serialisation of `value` as Python data.
pub(crate) fn to_py_data<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| PyValueError::new_err(e.to_string()))
}

pub(crate) fn points_to_array<'py>(py: Python<'py>, pts: &[Vec2]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| [p.x, p.y]).collect();
    numpy::ndarray::Array2::from_shape_vec((pts.len(), 2), flat)
        .expect("shape matches the data")
        .into_pyarray(py)
}

pub(crate) fn array_to_points(field: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec2>> {
    let view = a.as_array();
    if view.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "invalid `{field}`: expected an array of shape (n, 2), got {:?}",
            view.shape()
        )));
    }
    Ok(view.rows().into_iter().map(|r| Vec2::new(r[0], r[1])).collect())
}

pub(crate) fn method(name: &str) -> PyResult<Method> {
    Method::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        PyValueError::new_err(format!(
            "invalid `method` = {name:?}: known methods are {}",
            known.join(", ")
        ))
    })
}

pub(crate) fn render_args(
    width: &Bound<'_, PyAny>,
    height: &Bound<'_, PyAny>,
    view: &Bound<'_, PyAny>,
) -> PyResult<(u32, u32, f64)> {
    let int = |name: &str, v: &Bound<'_, PyAny>| -> PyResult<i64> {
        if v.is_instance_of::<PyBool>() || !v.is_instance_of::<PyInt>() {
            return Err(PyTypeError::new_err(format!(
                "invalid `{name}` = {}: expected an integer number of pixels",
                v.repr()?
            )));
        }
        v.extract::<i64>()
            .map_err(|_| PyValueError::new_err(format!("invalid `{name}` = {v}: out of range")))
    };
    let (w, h) = (int("render width", width)?, int("render height", height)?);
    if view.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(
            "invalid `render view` = True/False: expected metres",
        ));
    }
    let v: f64 = view.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "invalid `render view` = {}: expected metres",
            view.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    let (w, h) = asv_sim::render::check(w, h, v).map_err(to_py)?;
    Ok((w, h, v))
}

pub(crate) fn obstacle_rows<'py>(py: Python<'py>, world: &World) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<f64> = world
        .obstacles()
        .iter()
        .flat_map(|o| [o.position.x, o.position.y, o.radius])
        .collect();
    numpy::ndarray::Array2::from_shape_vec((world.obstacles().len(), 3), rows)
        .expect("shape matches the data")
        .into_pyarray(py)
}

pub(crate) fn frame_array<'py>(
    py: Python<'py>,
    task: &Task,
    width: &Bound<'py, PyAny>,
    height: &Bound<'py, PyAny>,
    view: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let (width, height, view) = render_args(width, height, view)?;
    let frame = asv_sim::render::render(task, width, height, view).map_err(to_py)?;
    rgb_array(py, frame, width, height)
}

/// A rendered frame's `height × width × 3` bytes as a numpy array.
pub(crate) fn rgb_array(py: Python<'_>, frame: Vec<u8>, width: u32, height: u32) -> PyResult<Bound<'_, PyArray3<u8>>> {
    numpy::ndarray::Array3::from_shape_vec((height as usize, width as usize, 3), frame)
        .map_err(|e| PyValueError::new_err(e.to_string()))
        .map(|a| a.into_pyarray(py))
}
