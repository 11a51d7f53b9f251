// Parameters of the lola_local_stabilizer_ik process (config/local_stabilizer_ik.yaml): the
// algorithm's (LocalStabilizerIkConfig, at the top level of the file), the predictive
// stabilizer's modification (section `modification`) and the node's own.
#pragma once

#include <string>

#include "lola/local_stabilizer_ik/local_stabilizer_ik.hpp"
#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"

namespace lola::local_stabilizer_ik {

struct NodeConfig {
  LocalStabilizerIkConfig algorithm;
  StabilizerModificationConfig modification;  // Delta w from rt/lola/stabilizer
  std::string time_mode = "realtime";  // reader QoS: realtime (newest sample) | lockstep (all)
  // A sensor tick this far after the last commanded one: the node was stalled and the hal
  // held the robot; resynchronize to the measured posture instead of jumping [s].
  double resync_gap_s = 0.02;
  // control/modification is published at every touchdown and at least this often [s].
  double modification_period_s = 0.02;
  // No sensors for this long: health STALE [s].
  double sensors_stale_s = 0.1;
  // The observer's estimate (rt/lola/estimate) replaces the hal's phi_m when it is valid and
  // its tick at most this far behind the sensors' tick [s].
  double estimate_stale_s = 0.005;
  // Lockstep only: the mpc_stabilizer's period_ticks and apply_delay_ticks. While it is
  // matched, a sample whose command tick is one of its apply ticks waits for that output, and
  // while an observer is matched a sample waits for the estimate of its tick, so a run does
  // not depend on timing; at most lockstep_wait_s, then it is answered without (counted).
  // Longer than the mpc_stabilizer's own wait for its inputs (2 s), which this one contains,
  // and shorter than the simulator's lockstep_timeout_s (5 s). Seconds, not tenths: a 2-core
  // machine busy with builds stalls single hops for over 0.3 s, and every expired wait is a
  // run that differs from the one before (seen: a lockstep push_in_place that fell). A dead
  // producer does not cost this per tick: it is unmatched within the participant lease (2 s).
  int stabilizer_period_ticks = 20;  // [ticks]
  int stabilizer_delay_ticks = 4;    // [ticks]
  double lockstep_wait_s = 3.0;
  template <class V>
  void visit(V& v) {
    algorithm.visit(v);
    v.section("modification", modification, "the predictive stabilizer's modification Delta w");
    v.choice("time_mode", time_mode, {"realtime", "lockstep"}, "reader QoS (DESIGN.md section 4)");
    v.field("resync_gap_s", resync_gap_s, "[s]", config::Range{0.002, 10.0});
    v.field("modification_period_s", modification_period_s, "[s]", config::Range{0.001, 10.0});
    v.field("sensors_stale_s", sensors_stale_s, "[s]", config::Range{0.002, 10.0});
    v.field("estimate_stale_s", estimate_stale_s, "[s]", config::Range{0.0, 1.0});
    v.field("stabilizer_period_ticks", stabilizer_period_ticks, "[ticks]", config::Range{1, 1000});
    v.field("stabilizer_delay_ticks", stabilizer_delay_ticks, "[ticks]", config::Range{0, 1000});
    v.field("lockstep_wait_s", lockstep_wait_s, "[s]", config::Range{0.001, 10.0});
  }
};

}  // namespace lola::local_stabilizer_ik
