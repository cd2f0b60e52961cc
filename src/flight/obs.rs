//! The 22-float raw observation (DESIGN.md order) and its names.

/// Observation length.
pub const OBS_DIM: usize = 22;

/// Observation entries in order; `teevtol.obs_version` 1 in ONNX metadata.
pub const OBS_NAMES: [&str; OBS_DIM] = [
    "cx", "cy", "cz", "dx_", "dy_", "dz_", "d_front", "d_back", "d_left", "d_right", "d_up", "d_down", "px",
    "py", "pz", "u", "v", "w", "E_rem", "E_t", "E_t-1", "E_t-2",
];

/// Version of this layout, written into policy metadata.
pub const OBS_VERSION: u32 = 1;
