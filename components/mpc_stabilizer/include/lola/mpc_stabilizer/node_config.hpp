// Parameters of the lola_mpc_stabilizer process (config/mpc_stabilizer.yaml): the algorithm's
// (PredictiveStabilizerConfig, at the top level of the file) and the node's own.
#pragma once

#include <string>

#include "lola/mpc_stabilizer/predictive_stabilizer.hpp"

namespace lola::mpc_stabilizer {

struct NodeConfig {
  PredictiveStabilizerConfig algorithm;
  std::string time_mode = "realtime";  // reader QoS: realtime (newest sample) | lockstep (all)
  int period_ticks = 20;               // one solve per this many device ticks (the paper: 20 ms)
  // The model's foot point mass is the subtree mass of this link (below the ankle, as the
  // local_stabilizer_ik's body_mass_ratio) and M the total mass, from the robot files.
  std::string foot_mass_link = "l_foot";
  double estimate_stale_s = 0.005;     // an older estimate: use the hal's phi_m instead [s]
  double lockstep_wait_s = 2.0;        // lockstep: wait this long for a solve's inputs [s]
  // What of the observer's estimate the model starts from: "all" (phi, phidot, z, zdot and
  // the disturbance) or "inclination" (phi, phidot; z from the static compression, zdot 0, as
  // lola_closed_loop, which runs without the observer).
  std::string estimate_states = "all";
  template <class V>
  void visit(V& v) {
    algorithm.visit(v);
    v.choice("time_mode", time_mode, {"realtime", "lockstep"}, "reader QoS (DESIGN.md section 4)");
    v.field("period_ticks", period_ticks, "solve period [ticks]", config::Range{1, 1000});
    v.field("foot_mass_link", foot_mass_link, "link whose subtree is the model's foot mass");
    v.field("estimate_stale_s", estimate_stale_s, "[s]", config::Range{0.0, 1.0});
    v.field("lockstep_wait_s", lockstep_wait_s, "[s]", config::Range{0.001, 10.0});
    v.choice("estimate_states", estimate_states, {"all", "inclination"}, "estimate states the model starts from");
  }
};

}  // namespace lola::mpc_stabilizer
