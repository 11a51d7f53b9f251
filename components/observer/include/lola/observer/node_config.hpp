// Parameters of the lola_observer process (config/observer.yaml): the algorithm's
// (ObserverConfig, at the top level of the file) and the node's own.
#pragma once

#include <string>

#include "lola/observer/biped_observer.hpp"

namespace lola::observer {

struct NodeConfig {
  ObserverConfig algorithm;
  std::string time_mode = "realtime";  // reader QoS: realtime (newest sample) | lockstep (all)
  double sensors_stale_s = 0.1;        // no sensors for this long: health STALE [s]
  template <class V>
  void visit(V& v) {
    algorithm.visit(v);
    v.choice("time_mode", time_mode, {"realtime", "lockstep"}, "reader QoS (DESIGN.md section 4)");
    v.field("sensors_stale_s", sensors_stale_s, "[s]", config::Range{0.002, 10.0});
  }
};

}  // namespace lola::observer
