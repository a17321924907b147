#include "python/spec.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "core/state_layout.hpp"
#include "python/fields.hpp"

namespace py = pybind11;

namespace lcp {
namespace {

// A chunk's noise and recording rows of the sensing entry: one per sample of the chunk.
void read_sensing_chunk(Sensing &sensing, const py::dict &run, int td, int nq, int nv, int chunk) {
  if (!run.contains("sensing") || run["sensing"].is_none()) return;
  const py::dict s = run["sensing"].cast<py::dict>();
  const py::ssize_t rows =
      sensing.sample_every ? chunk / sensing.sample_every + 1 : static_cast<py::ssize_t>(chunk) + 1;
  const py::list chains = entry(s, "sensing", "chains").cast<py::list>();
  if (chains.size() != 3)
    throw SpecError("engine: sensing['chains'] has " + std::to_string(chains.size()) +
                    " chains, expected 3 (X, q, I_a)");
  for (int k = 0; k < 3; ++k) {
    Chain &chain = sensing.chain[k];
    const py::dict c = chains[k].cast<py::dict>();
    chain.noise = c["noise"].is_none() ? nullptr : buffer<double>(c, "noise", rows * chain.size);
  }
  static const char *names[6] = {"measured_x",     "measured_q", "measured_x_dot",
                                 "measured_q_dot", "measured_i", "measured_di"};
  const int signal_sizes[6] = {td, nq, td, nv, nv, nv};
  if (value<bool>(s, "sensing", "record"))
    for (int k = 0; k < 6; ++k)
      sensing.record[k] = buffer<double>(s, names[k], rows * signal_sizes[k]);
}

// The sensing of a run from its optional "sensing" entry (sensing.py: engine_spec); `rows`
// samples are recorded and need noise.
void read_sensing(Sensing &sensing, const py::dict &run, int td, int nq, int nv, int steps,
                  int chunk) {
  const int sizes[3] = {td, nq, nv};
  for (int k = 0; k < 3; ++k) {
    Chain &chain = sensing.chain[k];
    chain.size = sizes[k];
    chain.bias = Vec::Zero(sizes[k]);
    chain.resolution = Vec::Zero(sizes[k]);
    chain.range = Vec::Constant(sizes[k], kInf);
  }
  if (!run.contains("sensing") || run["sensing"].is_none()) return;
  const py::dict s = run["sensing"].cast<py::dict>();
  sensing.estimator = value<int>(s, "sensing", "estimator");
  sensing.tau = value<double>(s, "sensing", "tau");
  sensing.sample_every = value<int>(s, "sensing", "sample_every");
  sensing.delay = value<int>(s, "sensing", "delay");
  if (s.contains("motor_encoder"))
    sensing.motor_encoder = value<bool>(s, "sensing", "motor_encoder");
  if (sensing.estimator < kIdeal || sensing.estimator > kDifference)
    throw SpecError("engine: sensing['estimator'] = " + std::to_string(sensing.estimator) +
                    ", expected one of lcp_control._engine.ESTIMATORS");
  if (sensing.sample_every < 0 || sensing.delay < 0)
    throw SpecError("engine: sensing['sample_every'] and ['delay'] must be ≥ 0");
  if (sensing.sample_every && sensing.delay >= steps / sensing.sample_every)
    throw SpecError("engine: sensing['delay'] = " + std::to_string(sensing.delay) +
                    " samples is as long as the run or longer (" +
                    std::to_string(steps / sensing.sample_every) +
                    " samples): no voltage would arrive");
  if (sensing.estimator == kDifference && sensing.sample_every == 0)
    throw SpecError("engine: a finite difference needs a controller rate (sample_every > 0)");
  if (sensing.estimator == kDirty && !(sensing.tau > 0.0))
    throw SpecError("engine: a dirty derivative needs sensing['tau'] > 0");
  if (sensing.sample_every && chunk % sensing.sample_every)
    throw SpecError("engine: a chunk of " + std::to_string(chunk) +
                    " steps is not a whole number of controller samples (" +
                    std::to_string(sensing.sample_every) + " steps each)");
  const py::list chains = entry(s, "sensing", "chains").cast<py::list>();
  if (chains.size() != 3)
    throw SpecError("engine: sensing['chains'] has " + std::to_string(chains.size()) +
                    " chains, expected 3 (X, q, I_a)");
  static const char *chain_names[3] = {"sensing chain of X", "sensing chain of q",
                                       "sensing chain of I_a"};
  for (int k = 0; k < 3; ++k) {
    Chain &chain = sensing.chain[k];
    const py::dict c = chains[k].cast<py::dict>();
    const int n = chain.size;
    chain.bias = vector(c, chain_names[k], "bias", n);
    chain.resolution = vector(c, chain_names[k], "resolution", n);
    chain.range = vector(c, chain_names[k], "range", n);
    chain.bandwidth = value<double>(c, chain_names[k], "bandwidth");
    chain.exact = c["noise"].is_none() && chain.bias.isZero(0.0) && chain.resolution.isZero(0.0) &&
                  std::isinf(chain.range.minCoeff());
  }
  read_sensing_chunk(sensing, run, td, nq, nv, chunk);
}

}  // namespace

void read_chunk(BatchRun &run, const std::shared_ptr<const Law> &law, const py::dict &spec,
                int chunk) {
  const Plant &plant = *run.plant;
  const int nq = plant.nq(), nv = plant.nv(), m = law->shape().state_size;
  const int td = law->shape().task_dim();
  const py::ssize_t ticks = 2 * static_cast<py::ssize_t>(chunk) + 1, n = chunk + 1;
  if (law->shape().nv != nv || law->shape().nq != nq)
    throw SpecError("engine: the law has nq = " + std::to_string(law->shape().nq) +
                    ", nv = " + std::to_string(law->shape().nv) +
                    ", the plant nq = " + std::to_string(nq) + ", nv = " + std::to_string(nv));
  // the run's state layout and its loop's signals depend on the law's state and feedback
  if (run.law && (law->shape().state_size != run.law->shape().state_size ||
                  law->shape().feedback != run.law->shape().feedback ||
                  law->shape().rows != run.law->shape().rows))
    throw SpecError(
        "engine: a chunk's law differs in feedback, task axes or state size from "
        "the run's");
  if (law->covered_ticks() >= 0 && law->covered_ticks() < ticks)
    throw SpecError("engine: the law's xi table has " + std::to_string(law->covered_ticks()) +
                    " rows, expected one per stage tick (" + std::to_string(ticks) + ")");
  run.law = law;
  RunInputs &in = run.inputs;
  in.xd = buffer<double>(spec, "xd", ticks * td);
  in.xd_dot = buffer<double>(spec, "xd_dot", ticks * td);
  in.phi = spec["phi"].is_none() ? nullptr : buffer<double>(spec, "phi", ticks * nv);
  Recording &rec = run.recording;
  rec.q = buffer<double>(spec, "q", n * nq);
  rec.q_dot = buffer<double>(spec, "q_dot", n * nv);
  rec.current = buffer<double>(spec, "current", n * nv);
  rec.state = m ? buffer<double>(spec, "coefficients", n * m) : nullptr;
  rec.voltage = buffer<double>(spec, "voltage_command", n * nv);
  rec.x = buffer<double>(spec, "x", n * 3);
  rec.bound = buffer<double>(spec, "bound", n);
  rec.robust_voltage = buffer<double>(spec, "robust_voltage", n);
  rec.near_singular = buffer<bool>(spec, "near_singular", n);
  const int ne = run.plant->drive_state_size();
  rec.drive_state = ne ? buffer<double>(spec, "drive_state", n * ne) : nullptr;
  read_sensing_chunk(run.sensing, spec, td, nq, nv, chunk);
}

BatchRun read_batch_run(const std::shared_ptr<const Plant> &plant,
                        const std::shared_ptr<const Law> &law, const py::dict &spec, int steps,
                        int chunk) {
  if (chunk < 1 || chunk > steps)
    throw SpecError("engine: a chunk of " + std::to_string(chunk) + " steps, expected 1.." +
                    std::to_string(steps));
  BatchRun run;
  run.plant = plant;
  const int nq = plant->nq(), nv = plant->nv(), m = law->shape().state_size;
  const int td = law->shape().task_dim();
  RunInputs &in = run.inputs;
  in.lo = buffer<double>(spec, "lo", nq);
  in.hi = buffer<double>(spec, "hi", nq);
  in.q0 = Eigen::Map<const Vec>(buffer<double>(spec, "q0", nq), nq);
  const int ny = StateLayout(nv, m, plant->drive_state_size()).initial_size();
  in.y0 = Eigen::Map<const Vec>(buffer<double>(spec, "y0", ny), ny);
  read_sensing(run.sensing, spec, td, nq, nv, steps, chunk);
  read_chunk(run, law, spec, chunk);
  return run;
}

}  // namespace lcp
