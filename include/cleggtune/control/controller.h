// Controllers and their registry. A controller type (SMC, SMC+Clegg, ...) is
// one header/source pair under control/ that declares, in one
// ControllerTypeInfo, the keys it accepts (with unit, range and doc), the
// gains a tuner may search and their default bounds, and how to build its
// law; listing it in BuiltInControllerTypes() (controller.cc) makes
// it available to simulate, tune, the reports and `cleggtune keys`.
//
// A type also declares its baselines (the types it is judged against by
// default) and whether it resets, so that comparison code names no type.
//
// The law is const (Controller); everything that changes during a run lives
// in its ControllerState, whose content (ControllerMemory) belongs to the
// type: the loop only holds it, so one controller serves many concurrent
// runs and a new type edits neither the loop nor the analyses.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/schema/schema.h"
#include "cleggtune/control/pseudoinverse.h"
#include "cleggtune/control/reset_element.h"
#include "cleggtune/control/super_twisting.h"
#include "cleggtune/model/parameters.h"

namespace cleggtune {

// Every key a registered type may use; which of them a type accepts is its
// ControllerTypeInfo's business (a key of another type is an error in a
// study file). The defaults are the paper's gains.
struct ControllerConfig {
  std::string name = "SMC";
  std::string type = "smc";     // a registered type: smc | smc_clegg | ...
  double lambda1 = 28.0;        // sliding-surface slope (1/s), eq. 13
  double k_d = 11.5;            // switching gain kD (m/s), eq. 22
  double delta = 0.8;           // boundary-layer smoothing (m), eq. 22
  double k_cl = 0.5;            // reset proportion K_Cl in [0, 1], eq. 27
  int reset_filter_window = 5;  // moving-average window W on the error derivative
  double pole = 0.0;            // reset element pole (1/s): 0 = integrator, > 0 FORE
  double gamma = 0.0;           // reset value factor in [-1, 1]: 0 full reset, 1 none
  double reset_dwell = 0.0;     // least time between two resets of one axis (s); 0: none
  double reset_deadband = 0.0;  // hysteresis b on the filtered error derivative (m/s); 0: none
  double k1 = 1.0;              // super-twisting sqrt gain (m^1/2/s)
  double k2 = 0.5;              // super-twisting integral gain (m/s^2)
  double sigma_min = 1e-3;      // below this singular value of J: damped least squares
  double damping = 1e-2;        // mu of the damped pseudoinverse (m)

  // The reset proportion the law uses: K_Cl for types with a reset element,
  // 0 for the others.
  double EffectiveKcl() const;
  // Whether this config's type accepts `key` ("K_Cl", "pole", ...).
  bool HasKey(std::string_view key) const;
  // A numeric key by its config name (lambda1, kD, delta, K_Cl, pole, ...):
  // the one accessor the tuner and the reports use. Throws
  // std::invalid_argument for a key the type does not accept.
  double Get(std::string_view key) const;
  void Set(std::string_view key, double value);

  // The type's keys against their ranges and rules; a message naming the
  // controller and each bad key otherwise.
  bool IsValid(std::string* error) const;

  // The key declaration (schema/schema.h): name, type, then the keys of the
  // type in a fixed order.
  template <typename Archive>
  void Serialize(Archive* a);
  std::string* Discriminator() { return &type; }  // read first: it decides the keys
  // Why `key` is not allowed here, when another type accepts it.
  std::string ExplainUnknownKey(const std::string& key) const;
};

// What a controller type keeps between samples of one run: each type derives
// its own (e.g. SlidingModeMemory) and only its Controller reads it.
struct ControllerMemory {
  virtual ~ControllerMemory() = default;
};

// One run's controller state: the type's memory, created by
// Controller::MakeState and handed back to every Controller::Step. Move-only.
class ControllerState {
 public:
  ControllerState() = default;
  explicit ControllerState(std::unique_ptr<ControllerMemory> memory) : memory_(std::move(memory)) {}

  // The memory as the type that made it (T: what its MakeState created).
  template <typename T>
  T& memory() {
    return static_cast<T&>(*memory_);
  }
  template <typename T>
  const T& memory() const {
    return static_cast<const T&>(*memory_);
  }

 private:
  std::unique_ptr<ControllerMemory> memory_;
};

struct ControlOutput {
  Input U;    // U_C + U_D (eq. 26 / 28)
  Input U_C;  // J+ (hd_dot + lambda1 e)
  Input U_D;  // the discontinuous term through J+
  TaskVector s;  // sliding surface (s or s_Cl)
  int resets = 0;  // axis resets fired at this sample
  // The reset element's filtered error derivative after this sample (the
  // run log's dbar); zero for a type without one.
  TaskVector dbar = TaskVector::Zero();
  bool damped = false;  // J+ was the damped pseudoinverse (counted by the loop)
  double sigma_min = 0.0;
};

// A controller law: const after construction.
class Controller {
 public:
  virtual ~Controller() = default;
  const ControllerConfig& config() const { return config_; }
  double sample_time() const { return sample_time_; }
  virtual ControllerState MakeState() const = 0;
  // Back to MakeState()'s state in place: integrals, reset filter, history.
  // A type that overrides it does so without allocating (the runtime's reset
  // is real-time safe); the default makes a new state.
  virtual void ResetState(ControllerState& state) const { state = MakeState(); }
  // One sample k: e_k = hd(t_k) - h_ee (measured), hd_dot at t_k and J at
  // q(t_k). Forms the memory from e_0..e_{k-1}, computes U_k and then
  // accumulates e_k for the next sample.
  virtual ControlOutput Step(ControllerState& state, const TaskVector& e, const TaskVector& hd_dot,
                             const TaskJacobian& J) const = 0;
  // The integral memory the stability analysis's one-step map sets (the
  // sliding surface's I_all for the sliding-mode family), or nullptr for a
  // type without one.
  virtual TaskVector* SurfaceIntegral(ControllerState& /*state*/) const { return nullptr; }

 protected:
  Controller(const ControllerConfig& config, double sample_time)
      : config_(config), sample_time_(sample_time) {}

 private:
  ControllerConfig config_;
  double sample_time_;
};

// ---- the registry -------------------------------------------------------

// One key of a controller type: its config name, where it lives in
// ControllerConfig, and its spec.
struct ControllerKey {
  const char* name;
  std::variant<double ControllerConfig::*, int ControllerConfig::*> member;
  KeySpec spec;
};

// A gain a tuner may search by default: [min, max] on a log or linear scale;
// `zero_case`: the value 0 is a search point too (a log scale cannot reach
// it), e.g. the pole of a reset element, whose 0 is the Clegg integrator.
// `opt_in`: searched only when a recipe names it (`gains:` or
// `gains_by_controller:`), never by the type's default space, so that adding
// such a gain (the reset rule's regularisation) changes no existing study.
struct TunableGain {
  std::string name;
  double min = 0.0;
  double max = 1.0;
  bool log_scale = true;
  bool zero_case = false;
  bool opt_in = false;
};

struct ControllerTypeInfo {
  std::string name;  // as written in `type:`
  std::string doc;   // one line
  std::vector<ControllerKey> keys;  // besides name and type, in writing order
  std::vector<TunableGain> tunable;  // the default search space (and the opt-in gains)
  // The types this one is judged against by default (`compare`'s pairs), in
  // order: e.g. smc_clegg against smc; none for a base law.
  std::vector<std::string> baselines;
  bool resets = false;  // it has a reset element (its resets are counted and reported)
  // Builds the law; throws std::invalid_argument for an invalid config.
  std::function<std::unique_ptr<Controller>(const ControllerConfig&, double sample_time)> make;

  const ControllerKey* FindKey(std::string_view key) const;
};

// Every registered type, in documentation order.
const std::vector<ControllerTypeInfo>& ControllerTypes();
// The type named `name`, or nullptr.
const ControllerTypeInfo* FindControllerType(std::string_view name);
std::vector<std::string> ControllerTypeNames();
// Whether `name` is a registered type that resets (ControllerTypeInfo::resets).
bool IsResetType(std::string_view name);

// The runtime's own check of `config` (no schema reader): its type is
// registered and each of the type's keys is finite and in its range; false
// with the message of ControllerConfig::IsValid otherwise.
bool CheckControllerConfig(const ControllerConfig& config, std::string* error);

// The law of `config` (throws std::invalid_argument when the config is
// invalid, its type unknown, or Ts <= 0).
std::unique_ptr<Controller> MakeController(const ControllerConfig& config, double sample_time);

}  // namespace cleggtune
