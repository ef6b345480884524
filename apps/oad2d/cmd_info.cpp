// oad2d info: version and the machine facts that decide speed (threads, BLAS backend), as JSON.
#include <cstdlib>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/core/version.hpp"
#include "oad2d/nn/runtime.hpp"

namespace {

void add_info(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print version, cores, network threads (and why) and BLAS backend as JSON");
  cmd->callback([] {
    const oad2d::BlasInfo blas = oad2d::warn_if_reference_blas();
    nlohmann::ordered_json j;
    j["version"] = OAD2D_VERSION;
    j["threads"] = oad2d::hardware_threads();  // cores
    const oad2d::ThreadPolicy policy = oad2d::nn::applied_thread_policy();
    const char* wait = std::getenv("OMP_WAIT_POLICY");
    j["network_threads"] = {{"threads", policy.threads},
                            {"intra_op", policy.intra_op},
                            {"source", policy.source},
                            {"blas_threads", oad2d::nn::blas_threads()},
                            {"omp_wait_policy", wait ? wait : "libgomp default (spin, then sleep)"}};
    j["blas"] = {{"backend", blas.backend}, {"path", blas.path}};
    std::cout << j.dump(2) << "\n";
  });
}

}  // namespace

OAD2D_REGISTER_COMMAND(info, add_info)
