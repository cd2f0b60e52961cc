//! Text forms of a path for other tools (pure formatting; the CLI writes
//! them): VTK legacy polydata for ParaView and the `teevtol-path/1` JSON.
//!
//! `teevtol-path/1` JSON: `{schema, field, od, objective, grid: {origin,
//! spacing, shape}, origin: [i,j,k], dest: [i,j,k], n_moves, cells: [[i,j,k],
//! …] (origin first), positions_m: [[x,y,z], …] (cell centres),
//! energy_j: [per move], time_s: [per move], total_energy_j, total_time_s}`;
//! `energy_j[m]`/`time_s[m]` belong to the move from `cells[m]` to
//! `cells[m+1]`, and the totals are their in-order sums.

use std::fmt::Write as _;

use serde_json::json;

use crate::flight::PathRecord;
use crate::Grid;

/// Schema tag of the path JSON.
pub const PATH_SCHEMA: &str = "teevtol-path/1";

/// The `teevtol-path/1` document of a path.
pub fn path_json(
    path: &PathRecord,
    grid: &Grid,
    field: &str,
    od: &str,
    objective: &str,
) -> serde_json::Value {
    let pos: Vec<[f64; 3]> = path.cells.iter().map(|c| grid.centre(*c)).collect();
    json!({
        "schema": PATH_SCHEMA,
        "field": field,
        "od": od,
        "objective": objective,
        "grid": grid,
        "origin": path.cells.first(),
        "dest": path.cells.last(),
        "n_moves": path.n_moves(),
        "cells": path.cells,
        "positions_m": pos,
        "energy_j": path.energy_j,
        "time_s": path.time_s,
        "total_energy_j": path.total_energy_j(),
        "total_time_s": path.total_time_s(),
    })
}

/// VTK legacy ASCII polydata: one point per cell centre, one line per move
/// with cell data `energy_j` and `time_s` (colour by energy in ParaView).
pub fn path_vtk(path: &PathRecord, grid: &Grid, title: &str) -> String {
    let n = path.cells.len();
    let m = path.n_moves();
    let mut s = String::with_capacity(64 * (n + 3 * m));
    let title: String = title.chars().filter(|c| *c != '\n').take(200).collect();
    let _ = write!(s, "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n");
    for c in &path.cells {
        let p = grid.centre(*c);
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "LINES {m} {}", 3 * m);
    for i in 0..m {
        let _ = writeln!(s, "2 {i} {}", i + 1);
    }
    let _ = writeln!(s, "CELL_DATA {m}");
    for (name, values) in [("energy_j", &path.energy_j), ("time_s", &path.time_s)] {
        let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
        for v in values.iter() {
            let _ = writeln!(s, "{v}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtk_and_json_carry_every_move() {
        let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [4, 4, 4] };
        let mut p = PathRecord::starting_at([0, 0, 1]);
        p.push([1, 0, 1], 700.0, 0.5);
        p.push([2, 1, 1], 1000.0, 0.75);
        let vtk = path_vtk(&p, &grid, "t");
        assert!(vtk.contains("POINTS 3 double\n5 5 15\n15 5 15\n25 15 15\n"));
        assert!(vtk.contains("LINES 2 6\n2 0 1\n2 1 2\n"));
        assert!(vtk.contains("SCALARS energy_j double 1\nLOOKUP_TABLE default\n700\n1000\n"));
        let j = path_json(&p, &grid, "F", "OD1", "energy");
        assert_eq!(j["total_energy_j"], 1700.0);
        assert_eq!(j["cells"][2], json!([2, 1, 1]));
        assert_eq!(j["schema"], PATH_SCHEMA);
    }
}
