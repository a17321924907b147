// The engine's objects from the dicts Python builds: the rigid body (model_spec.py;
// body_spec.cpp), the plant (plant.py, drive.py; plant_spec.cpp), the law (the laws;
// law_spec.cpp) and a batch's run with its sensing (engine.py, sensing.py;
// batch_run_spec.cpp). Every array is checked on the way in (fields.hpp); a malformed one
// raises SpecError (ParameterError in Python) naming the field, the expected and the actual
// shape.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>

#include "core/batch_run.hpp"
#include "core/law.hpp"
#include "core/plant.hpp"

namespace lcp {

BodyArrays read_body(const pybind11::dict &spec, const char *where);
std::shared_ptr<Plant> read_plant(const pybind11::dict &spec);
std::shared_ptr<Law> read_law(const pybind11::dict &spec);
// A run of `steps` steps on `plant` with `law`, holding its first chunk of `chunk` steps; the
// dict's arrays are its inputs and buffers (they must outlive the chunk).
BatchRun read_batch_run(const std::shared_ptr<const Plant> &plant,
                        const std::shared_ptr<const Law> &law, const pybind11::dict &spec,
                        int steps, int chunk);
// The next chunk of a run: its law (the same shape, with its own tables), tables and buffers.
void read_chunk(BatchRun &run, const std::shared_ptr<const Law> &law, const pybind11::dict &spec,
                int chunk);

}  // namespace lcp
