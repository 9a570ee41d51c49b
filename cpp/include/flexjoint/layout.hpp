// Named layouts of packed vectors and table rows: the C++ side of flexjoint/native/schema.py.
//
// Python declares each layout once (a Schema of named fields whose sizes are functions of
// n, n_f, kappa, r, du) and hands the kernels its Layout for one system: name -> (start,
// size). The kernels resolve the names they use once, into the structs below, checking
// every size where they take the layout (std::invalid_argument naming the schema and the
// field), and index nothing by hand. No Python here.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace fj {

// One field of a layout: entries [start, start + size).
struct Slice {
  int start = 0;
  int size = 0;
};

// A schema laid out for one system (flexjoint.native.schema.Layout).
class Layout {
 public:
  Layout() = default;
  Layout(std::string schema, std::map<std::string, Slice> fields)
      : schema_(std::move(schema)), fields_(std::move(fields)) {
    for (const auto& [name, s] : fields_) {
      if (s.start < 0 || s.size < 0)
        throw std::invalid_argument(schema_ + "." + name + " has a negative start or size");
      if (s.start + s.size > width_) width_ = s.start + s.size;
    }
  }

  const std::string& schema() const { return schema_; }
  int width() const { return width_; }
  bool has(const std::string& name) const { return fields_.count(name) != 0; }
  const std::map<std::string, Slice>& fields() const { return fields_; }

  // The field `name`, which must have `size` entries.
  Slice at(const std::string& name, int size) const {
    const auto it = fields_.find(name);
    if (it == fields_.end())
      throw std::invalid_argument("the " + schema_ + " layout has no field '" + name + "'");
    if (it->second.size != size)
      throw std::invalid_argument(schema_ + "." + name + " must have " + std::to_string(size) +
                                  " entries, the layout gives it " +
                                  std::to_string(it->second.size));
    return it->second;
  }

  // The field `name` if the layout has it (then with `size` entries), else an empty slice.
  Slice optional(const std::string& name, int size) const {
    return has(name) ? at(name, size) : Slice{};
  }

 private:
  std::string schema_;
  std::map<std::string, Slice> fields_;
  int width_ = 0;
};

// The sizes a system gives the layouts (flexjoint.native.schema.Dims).
struct Dims {
  int n = 0, nf = 0, kappa = 0, r = 0, du = 0;
  bool two_stage = false;
};

// schema.ROW: the bounded row both loops log per tick.
struct RowFields {
  Slice q, dq, qm, dqm, tau_s, lam, u, psi, drift;
  int width = 0;
  static RowFields of(const Layout& l, const Dims& d) {
    RowFields f;
    f.q = l.at("q", d.n);
    f.dq = l.at("dq", d.n);
    f.qm = l.at("qm", d.n);
    f.dqm = l.at("dqm", d.n);
    f.tau_s = l.at("tau_s", d.n);
    f.lam = l.at("lam", d.kappa);
    f.u = l.at("u", d.n);
    f.psi = l.at("psi", d.kappa);
    f.drift = l.at("drift", 1);
    f.width = l.width();
    return f;
  }
};

// schema.MEASUREMENT: the compiled plant's measurement.
struct MeasurementFields {
  Slice tau_s, dtau_s, lam, dlam, psi;
  int width = 0;
  static MeasurementFields of(const Layout& l, const Dims& d) {
    MeasurementFields f;
    f.tau_s = l.at("tau_s", d.nf);
    f.dtau_s = l.at("dtau_s", d.nf);
    f.lam = l.at("lam", d.kappa);
    f.dlam = l.at("dlam", d.kappa);
    f.psi = l.at("psi", d.kappa);
    f.width = l.width();
    return f;
  }
};

// schema.OUTPUT, EXTRAS and MEMORY: a controller tick's output, logged extras and the
// memory it carries to the next tick (absent fields are empty slices).
struct StepFields {
  Slice u, tau_sd;                  // output
  Slice z, d1, d2, du, P;           // extras
  Slice mz, mP, mprev, mprev_d1;    // memory
  int output = 0, extras = 0, memory = 0;  // widths
  static StepFields of(const Layout& out, const Layout& ex, const Layout& mem, const Dims& d) {
    StepFields f;
    f.u = d.two_stage ? out.at("u", d.n) : Slice{};
    f.tau_sd = out.at("tau_sd", d.n);
    f.z = ex.at("z", d.kappa);
    if (d.two_stage) {
      f.d1 = ex.at("tau_sd_dot", d.n);
      f.d2 = ex.at("tau_sd_ddot", d.n);
    }
    f.du = ex.optional("delta_u", d.du);
    f.P = ex.optional("P_hat", d.r);
    f.mz = mem.at("z", d.kappa);
    f.mP = mem.at("P_hat", d.r);
    f.mprev = mem.at("tau_sd_prev", d.n);
    f.mprev_d1 = mem.at("tau_sd_dot_prev", d.n);
    f.output = out.width();
    f.extras = ex.width();
    f.memory = mem.width();
    return f;
  }
};

// schema.SENSOR_LANES: the lanes of the truth a sensor pipeline reads and of its readings.
struct LaneFields {
  Slice q, dq, tau_s, dtau_s, lam, dlam, qm, dqm;
  int width = 0;
  static LaneFields of(const Layout& l, const Dims& d) {
    LaneFields f;
    f.q = l.at("q", d.n);
    f.dq = l.at("dq", d.n);
    f.tau_s = l.at("tau_s", d.n);
    f.dtau_s = l.at("dtau_s", d.n);
    f.lam = l.at("lam", d.kappa);
    f.dlam = l.at("dlam", d.kappa);
    f.qm = l.at("qm", d.n);
    f.dqm = l.at("dqm", d.n);
    f.width = l.width();
    return f;
  }
};

// schema.COUNTERS: the whole-run loop's counters.
struct CounterFields {
  int done = 0, has_differences = 0, status = 0, width = 0;
  static CounterFields of(const Layout& l) {
    return {l.at("done", 1).start, l.at("has_differences", 1).start, l.at("status", 1).start,
            l.width()};
  }
};

}  // namespace fj
