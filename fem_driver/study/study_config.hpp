#pragma once
// The configuration of `fem_driver study CONFIG` (docs/fem/compare_study.md §5): the paper's
// Table 1 and Fig. 6 from one file. Defaults live in the member initializers below.
//
//   {
//     "name": "fig6_kc_vs_rl",
//     "output": {"dir": "output/studies/fig6_kc_vs_rl", "vtu": true, "hdf5": false},
//     "generator": "../rve/cubic_series.json",          // the RVEs (one per grain radius)
//     "campaign": "../campaigns/identify_cubic_5x5.json",// its jobs identify them
//     "database": "../../output/databases/fig6_cubic_5x5",
//     "boundaries": ["relaxed", "affine"],              // RVE boundary modes of the FEM cases
//     "modes": ["dem", "database_full", "database_isotropic"],  // and "dns"
//     "problem": {"mesh": {...}, "boundary_conditions": {...}, "loading": {...}, "solver": {...}},
//     "meshes": {"circular": {...}, "stepped": {...}},   // instead of problem.mesh: every case on each
//     "sections": [{"name": "Kc_2R", "cells": 1}, {"name": "Kc_0.02", "width": 0.02},
//                  {"name": "ligament", "to_edge": true}],  // section_stress probes above the hole
//     "table1_readings": "../identification/table1.json",
//     "plot": {"python": "/usr/bin/python3", "script": "../../tools/plot_kc_vs_rl.py"}
//   }
//
// Paths other than output.dir are relative to the config file's folder; output.dir is
// relative to the working directory, as in every fem_driver config.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace polargrain::fem_driver {

/// The paper's Fig. 6 point of the FEM-DEM model: Kc "about 2.6" at grain radius 0.05 m
/// (Wang & Sun §4, beside Table 1 whose l = 0.0359 m gives r/l = 1.39 for r = 0.05 m).
inline constexpr double paper_fig6_kc = 2.6;
inline constexpr double paper_fig6_grain_radius = 0.05;  ///< [m]

/// One hole mesh of the study's cases: plate_with_hole or stepped_hole_plate (whose
/// grain_radius the study sets to each case's R).
struct StudyMesh {
  std::string label;  ///< the key of `meshes`; empty for problem.mesh
  nlohmann::json mesh;
  bool stepped = false;
};

/// A section_stress probe the study places per case on x = 0 above the hole: from the hole's
/// top face (the stepped outline's at R; on the circular hole the first cell face at or above
/// r, so that the DNS's segment is the same) over `cells` cells of 2R, `width` metres, or to
/// the plate's edge.
struct StudySection {
  std::string name;
  int cells = 0;
  double width = 0.0;
  bool to_edge = false;
};

struct StudyConfig {
  std::string name;                  ///< "name", else the config file's stem
  std::filesystem::path output_dir;  ///< required
  bool vtu = true;                   ///< field VTU + PVD of every case
  bool hdf5 = false;                 ///< results.h5 of every case
  std::filesystem::path generator;   ///< rve_generator config making the RVEs (required)
  std::filesystem::path campaign;    ///< rve_sampler campaign whose jobs identify them (required)
  std::filesystem::path database;    ///< default <output.dir>/database
  std::vector<std::string> boundaries = {"relaxed", "affine"};
  std::vector<std::string> modes = {"dem", "database_full", "database_isotropic"};
  /// The hole problem: a fem_driver config without material, output and compare (validated
  /// as one when the study is parsed); mesh.generator plate_with_hole or stepped_hole_plate.
  nlohmann::json problem;
  std::vector<StudyMesh> meshes;  ///< `meshes` in key order, else problem.mesh alone
  std::vector<StudySection> sections;
  bool dns = false;  ///< "dns" is one of the modes
  double hole_radius = 0.0;  ///< [m], problem.mesh.hole_radius
  double half_width = 0.0;   ///< [m], problem.mesh.half_width (the plate is 2 x that wide)
  /// rve_size_study config whose boundary modes, couple-stress forms and curvature maps are
  /// the readings of Table 1 shown for the RVE of the paper's grain radius (optional).
  std::filesystem::path table1_readings;
  std::filesystem::path python = "/usr/bin/python3";
  std::filesystem::path plot_script;         ///< required
  std::filesystem::path probes_plot_script;  ///< plot.probes_script: probes_vs_R.png (optional)
  std::string file;                   ///< the config file (messages, relative paths)
  nlohmann::json resolved;            ///< the resolved study config (recorded in study.json)
};

/// Reads and validates the whole study config (unknown keys are errors naming the key);
/// the problem is checked as a fem_driver config with a placeholder elastic material.
StudyConfig parse_study_config(const ConfigDocument& doc);

}  // namespace polargrain::fem_driver
