#pragma once
// Runs one job of a campaign on one RVE and returns the record the database stores
// (docs/rve_sampler.md §Jobs). Never throws for a physical failure: a solve that does not
// converge gives status "failed" with its reason and no data (never a result); only
// programming or input errors (an invalid law) throw.
//
//   database::JobRecord r = run_job(rve, job, key, solver_options);
#include <filesystem>
#include <string>

#include "database/records.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_state.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "rve_generator/rve.hpp"
#include "rve_sampler/job_definition.hpp"

namespace polargrain::rve_sampler {

/// Per increment k of the path: E_k, S_k (homogenized, consistent couple stress), the
/// tangent at the committed state (job.tangent), and the micro state columns coordination,
/// active_contacts, intact_bonds, broken_bonds, sliding_fraction, unbalanced_ratio,
/// newton_iterations, residual_ratio, tangent_method (0 none, 1 condensed, 2 perturbation).
/// With `vtk_dir`: the RVE's grains and contacts (dem/rve/rve_vtk.hpp) at the reference and
/// after every converged increment k, vtk_dir/<key12>/step_NNNN_{grains,contacts}.vtp
/// (NNNN = k, TimeValue k) and grains.pvd, contacts.pvd there.
database::JobRecord run_path_job(const rve_generator::Rve& rve, const PathJob& job, const std::string& key,
                                 const dem::QuasiStaticOptions& solver, const std::filesystem::path& vtk_dir = {});
/// identify() (identification.hpp) with the job's boundary, delta and prestrain.
database::JobRecord run_perturbation_job(const rve_generator::Rve& rve, const PerturbationJob& job,
                                         const std::string& key, const dem::QuasiStaticOptions& solver);
/// `vtk_dir`: run_path_job's (a perturbation job writes none: its six perturbed solves are
/// no single state).
database::JobRecord run_job(const rve_generator::Rve& rve, const JobDefinition& job, const std::string& key,
                            const dem::QuasiStaticOptions& solver, const std::filesystem::path& vtk_dir = {});

}  // namespace polargrain::rve_sampler
