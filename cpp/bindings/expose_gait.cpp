// Gait types, Algorithm 1 and the step plan of Eq. 21.
#include "bindings/expose.hpp"

#include "core/gait.hpp"

namespace quadctl::bindings {

void expose_gait(py::module_& m) {
  // ---- Gait and Algorithm 1 ------------------------------------------------------------------
  m.attr("LEG_NAMES") = py::make_tuple("FR", "FL", "RR", "RL");
  py::enum_<GaitType> gait(m, "Gait", "Gait type: static walk or trot (Sec. 2.4, Fig. 3/4).");
  gait.value("STATIC_WALK", GaitType::StaticWalk).value("TROT", GaitType::Trot);
  reject_unknown_values(gait, "Gait", GaitType::Trot);
  m.def("gait_from_name", &gait_from_name, py::arg("name"),
        "Gait for a config name: 'walk' / 'static_walk' or 'trot'; raises ValueError otherwise.");
  m.def(
      "gait_phase_offsets", [](GaitType g) { return as_vector(gait_phase_offsets(g)); }, py::arg("gait"),
      "Relative phase (cycle fraction) by which each leg (FR, FL, RR, RL) lags the gait clock.");
  m.def("leg_phase", &leg_phase, py::arg("clock_phase"), py::arg("offset"),
        "frac(clock_phase - offset): the leg's phase s in [0, 1); s = 0 is mid-swing.");
  py::class_<StepLimits>(m, "StepLimits", "Limits of Algorithm 1.")
      .def(py::init([](double max_length, double min_frequency, double max_frequency) {
             StepLimits l{max_length, min_frequency, max_frequency};
             validate(l);
             return l;
           }),
           py::arg("max_length") = StepLimits{}.max_length,
           py::arg("min_frequency") = StepLimits{}.min_frequency,
           py::arg("max_frequency") = StepLimits{}.max_frequency)
      .def_readonly("max_length", &StepLimits::max_length)
      .def_readonly("min_frequency", &StepLimits::min_frequency)
      .def_readonly("max_frequency", &StepLimits::max_frequency);
  m.def(
      "step_length_frequency_algorithm1",
      [](double v, const StepLimits& l) {
        const auto r = step_length_frequency_algorithm1(v, l);
        return py::make_tuple(r.length, r.frequency);
      },
      py::arg("speed"), py::arg("limits") = StepLimits{},
      "Algorithm 1 exactly as printed: (step length cp [m], step frequency [Hz]) for a leg speed.");
  m.def(
      "step_length_frequency",
      [](double v, const StepLimits& l) {
        const auto r = step_length_frequency(v, l);
        return py::make_tuple(r.length, r.frequency);
      },
      py::arg("speed"), py::arg("limits") = StepLimits{},
      "Closed form of Algorithm 1: (step length [m], step frequency [Hz]).");
  m.def(
      "plan_steps",
      [](const std::array<double, kNumLegs>& speeds, const StepLimits& l) {
        const StepPlan p = plan_steps(speeds, l);
        return py::make_tuple(p.frequency, as_vector(p.length));
      },
      py::arg("leg_speeds"), py::arg("limits") = StepLimits{},
      "Shared frequency from the fastest leg (Algorithm 1) and d_i = v_i / f (Eq. 21): "
      "(frequency, [d_FR, d_FL, d_RR, d_RL]).");
}

}  // namespace quadctl::bindings
