//! City geometry: OpenStreetMap buildings → closed solids (OBJ), user OBJ
//! checks, the voxel `solid` mask and obstacle distances, the 18 areas and
//! OD-pair sets.
