//! HDF5 dimension scales: `/fields/w`'s dimensions are
//! *attached* to `/time`, `/grid/z` and `/grid/s`, so h5py
//! (`ds.dims[1][0]`), xarray, Panoply or HDFView show each axis with its
//! coordinates without knowing this project. The crate we use for HDF5
//! has no binding for the high-level library's `H5DS*` calls, so they are
//! declared here (HDF5 ≥ 1.8, `libhdf5_hl`, linked through `hdf5-sys`'s
//! `hl` feature) and called under the library's global lock.

use hdf5_sys::h5::herr_t;
use hdf5_sys::h5i::hid_t;
use std::ffi::{c_char, c_int, c_uint, c_void, CString};

type Visitor = unsafe extern "C" fn(dset: hid_t, dim: c_uint, scale: hid_t, data: *mut c_void) -> herr_t;

#[link(name = "hdf5_hl")]
extern "C" {
    fn H5DSset_scale(dsid: hid_t, dimname: *const c_char) -> herr_t;
    fn H5DSattach_scale(did: hid_t, dsid: hid_t, idx: c_uint) -> herr_t;
    fn H5DSget_num_scales(did: hid_t, dim: c_uint) -> c_int;
    fn H5DSiterate_scales(did: hid_t, dim: c_uint, idx: *mut c_int, visitor: Visitor, data: *mut c_void) -> herr_t;
}

/// The attributes through which HDF5 keeps dimension scales. They hold
/// object references (file addresses), so the content digest reads the
/// attachments through [`attached`] instead of these bytes.
pub(crate) const RESERVED_ATTRS: [&str; 4] = ["CLASS", "NAME", "REFERENCE_LIST", "DIMENSION_LIST"];

fn check(what: &str, rc: herr_t) -> Result<(), String> {
    if rc < 0 {
        Err(format!("{what} failed"))
    } else {
        Ok(())
    }
}

/// Makes `ds` a dimension scale named `name`.
pub fn set_scale(ds: &hdf5::Dataset, name: &str) -> Result<(), String> {
    let c = CString::new(name).map_err(|e| e.to_string())?;
    // SAFETY: a live dataset id and a NUL-terminated string, under HDF5's lock.
    let rc = hdf5::sync::sync(|| unsafe { H5DSset_scale(ds.id(), c.as_ptr()) });
    check(&format!("H5DSset_scale({name})"), rc)
}

/// Attaches the scale `scale` to dimension `dim` of `ds`.
pub(crate) fn attach(ds: &hdf5::Dataset, scale: &hdf5::Dataset, dim: usize) -> Result<(), String> {
    let dim = c_uint::try_from(dim).map_err(|e| e.to_string())?;
    // SAFETY: two live dataset ids, under HDF5's lock.
    let rc = hdf5::sync::sync(|| unsafe { H5DSattach_scale(ds.id(), scale.id(), dim) });
    check(&format!("H5DSattach_scale({}, dim {dim})", ds.name()), rc)
}

unsafe extern "C" fn push_name(_dset: hid_t, _dim: c_uint, scale: hid_t, data: *mut c_void) -> herr_t {
    // SAFETY: `data` is the `Vec<String>` passed by `attached`, alive for the call.
    let names = unsafe { &mut *(data as *mut Vec<String>) };
    let mut buf = vec![0u8; 1024];
    // SAFETY: `buf` has the length we pass.
    let n = unsafe { hdf5_sys::h5i::H5Iget_name(scale, buf.as_mut_ptr() as *mut c_char, buf.len()) };
    if n < 0 {
        return -1;
    }
    buf.truncate((n as usize).min(buf.len() - 1));
    names.push(String::from_utf8_lossy(&buf).into_owned());
    0
}

/// The paths of the scales attached to each dimension of `ds` (empty
/// lists for a dataset without scales).
pub(crate) fn attached(ds: &hdf5::Dataset) -> Result<Vec<Vec<String>>, String> {
    let mut out = Vec::new();
    for dim in 0..ds.ndim() {
        let d = dim as c_uint;
        let mut names: Vec<String> = Vec::new();
        let rc = hdf5::sync::sync(|| {
            // SAFETY: a live dataset id; the visitor writes only into `names`.
            unsafe {
                if H5DSget_num_scales(ds.id(), d) <= 0 {
                    return 0;
                }
                H5DSiterate_scales(
                    ds.id(),
                    d,
                    std::ptr::null_mut(),
                    push_name,
                    &mut names as *mut Vec<String> as *mut c_void,
                )
            }
        });
        check(&format!("H5DSiterate_scales({}, dim {dim})", ds.name()), rc)?;
        out.push(names);
    }
    Ok(out)
}
