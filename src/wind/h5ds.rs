//! HDF5 dimension scales (the `H5DS` API of libhdf5_hl), which hdf5-metno does
//! not wrap. They are what lets netCDF-aware readers (xarray via h5netcdf)
//! name the dimensions of every dataset.

use std::ffi::CString;

use hdf5_sys::h5i::hid_t;

// The search path of libhdf5_hl is the one hdf5-sys already emits for libhdf5
// (Debian: /usr/lib/x86_64-linux-gnu/hdf5/serial), so only the name is needed.
#[link(name = "hdf5_hl")]
unsafe extern "C" {
    fn H5DSset_scale(dsid: hid_t, dimname: *const std::ffi::c_char) -> i32;
    fn H5DSattach_scale(did: hid_t, dsid: hid_t, idx: u32) -> i32;
    fn H5DSis_scale(did: hid_t) -> i32;
}

/// Marks dataset `scale` as a dimension scale called `name`.
pub(crate) fn set_scale(scale: &hdf5::Dataset, name: &str) -> Result<(), String> {
    let c = CString::new(name).map_err(|e| e.to_string())?;
    // SAFETY: the id is a live dataset id owned by `scale` for the duration of the call.
    let rc = hdf5::sync::sync(|| unsafe { H5DSset_scale(scale.id(), c.as_ptr()) });
    if rc < 0 {
        return Err(format!("H5DSset_scale({name}) failed"));
    }
    Ok(())
}

/// Attaches dimension scale `scale` to dimension `idx` of `data`.
pub(crate) fn attach_scale(data: &hdf5::Dataset, scale: &hdf5::Dataset, idx: u32) -> Result<(), String> {
    // SAFETY: both ids are live dataset ids for the duration of the call.
    let rc = hdf5::sync::sync(|| unsafe { H5DSattach_scale(data.id(), scale.id(), idx) });
    if rc < 0 {
        return Err(format!("H5DSattach_scale(dim {idx}) failed"));
    }
    Ok(())
}

/// Whether `ds` is a dimension scale.
pub(crate) fn is_scale(ds: &hdf5::Dataset) -> bool {
    // SAFETY: the id is a live dataset id for the duration of the call.
    hdf5::sync::sync(|| unsafe { H5DSis_scale(ds.id()) }) > 0
}
