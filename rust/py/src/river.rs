//! `River`: a river reach.

use crate::convert::*;
use asv_sim::geom::Vec2;
use asv_sim::river::{Crs, Current, GeneratorParams, River};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use std::sync::Arc;

/// A river reach: banks, centreline, arc-length frame and current.
#[pyclass(name = "River", module = "asv_gym._core", frozen)]
pub(crate) struct PyRiver {
    pub(crate) inner: Arc<River>,
}

impl PyRiver {
    fn wrap(river: asv_sim::Result<River>) -> PyResult<Self> {
        Ok(PyRiver {
            inner: Arc::new(river.map_err(to_py)?),
        })
    }
}

#[pymethods]
impl PyRiver {
    /// The built-in Kerian reach of the source paper.
    #[staticmethod]
    fn kerian() -> PyResult<Self> {
        Self::wrap(asv_sim::river::kerian_reach())
    }

    /// A procedural river; keyword arguments are the generator's parameters.
    #[staticmethod]
    #[pyo3(signature = (**params))]
    fn generate(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p: GeneratorParams = match params {
            Some(d) => depythonize("river parameters", d.as_any())?,
            None => GeneratorParams::default(),
        };
        Self::wrap(p.generate())
    }

    /// Bank lines from a GeoJSON file: `crs` is `"wgs84"` (longitude and latitude, RFC 7946),
    /// `"planar"` (metres) or `None` to take the document's word (WGS84 unless it declares a
    /// projected CRS).
    #[staticmethod]
    #[pyo3(signature = (path, crs = None))]
    fn from_geojson(path: &str, crs: Option<&str>) -> PyResult<Self> {
        let crs = crs
            .map(|c| {
                serde_json::from_value::<Crs>(Value::String(c.to_string()))
                    .map_err(|e| PyValueError::new_err(format!("invalid `crs` = {c:?}: {e}")))
            })
            .transpose()?;
        Self::wrap(River::from_geojson_file(path, crs))
    }

    /// Bank lines from a CSV file with header `bank,x,y`.
    #[staticmethod]
    fn from_csv(path: &str) -> PyResult<Self> {
        Self::wrap(River::from_csv_file(path))
    }

    /// Bank lines given as (n, 2) arrays, upstream to downstream.
    #[staticmethod]
    fn from_banks(left: PyReadonlyArray2<'_, f64>, right: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        let (l, r) = (array_to_points("left", &left)?, array_to_points("right", &right)?);
        Self::wrap(River::from_banks(l, r))
    }

    /// Centreline length, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// Centreline vertices, shape (n, 2).
    #[getter]
    fn centreline<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_array(py, self.inner.centreline())
    }

    /// Left bank vertices, shape (n, 2).
    #[getter]
    fn left_bank<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_array(py, self.inner.left_bank())
    }

    /// Right bank vertices, shape (n, 2).
    #[getter]
    fn right_bank<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_array(py, self.inner.right_bank())
    }

    /// Station of each centreline vertex, m.
    #[getter]
    fn stations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.stations().to_vec().into_pyarray(py)
    }

    /// `(s, offset, tangent_heading, half_left, half_right)` of the point (x, y).
    fn frame(&self, x: f64, y: f64) -> (f64, f64, f64, f64, f64) {
        let f = self.inner.frame(Vec2::new(x, y));
        (f.s, f.offset, f.tangent_heading, f.half_left, f.half_right)
    }

    /// Whether (x, y) is water.
    fn is_water(&self, x: f64, y: f64) -> bool {
        self.inner.is_water(Vec2::new(x, y))
    }

    /// Closest-point distances (left, right) to the banks, m.
    fn bank_distances(&self, x: f64, y: f64) -> (f64, f64) {
        self.inner.bank_distances(Vec2::new(x, y))
    }

    /// Distances (left, right) to the banks along the beam of a vessel heading `psi` (rad).
    #[pyo3(signature = (x, y, psi, max_range = 1000.0))]
    fn beam_distances(&self, x: f64, y: f64, psi: f64, max_range: f64) -> (f64, f64) {
        self.inner.beam_distances(Vec2::new(x, y), psi, max_range)
    }

    /// Width at station `s`, m.
    fn width_at(&self, s: f64) -> f64 {
        self.inner.width_at(s)
    }

    /// Point at station `s` and lateral offset `offset`.
    #[pyo3(signature = (s, offset = 0.0))]
    fn point_at(&self, s: f64, offset: f64) -> (f64, f64) {
        let p = self.inner.point_at(s, offset);
        (p.x, p.y)
    }

    /// Water velocity (vx, vy) at (x, y), m/s, for a current of mid-channel speed `max_speed`
    /// (positive downstream) and profile exponent `exponent`.
    #[pyo3(signature = (x, y, max_speed, exponent = 2.0))]
    fn current_at(&self, x: f64, y: f64, max_speed: f64, exponent: f64) -> PyResult<(f64, f64)> {
        let current = Current { max_speed, exponent };
        current.validate("").map_err(to_py)?;
        let c = self.inner.current_at(&current, Vec2::new(x, y));
        Ok((c.x, c.y))
    }

    fn __repr__(&self) -> String {
        format!(
            "River(length={:.1} m, vertices={})",
            self.inner.length(),
            self.inner.centreline().len()
        )
    }
}
