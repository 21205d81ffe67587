#include "cleggtune/control/controller.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/number_format.h"
#include "cleggtune/control/smc.h"
#include "cleggtune/control/super_twisting_smc.h"

namespace cleggtune {
namespace {

// The built-in types, in documentation order: adding a type is one line here
// plus its own header/source pair.
std::vector<ControllerTypeInfo> BuiltInControllerTypes() {
  std::vector<ControllerTypeInfo> types;
  for (auto& t : SmcTypes()) types.push_back(std::move(t));
  for (auto& t : SuperTwistingTypes()) types.push_back(std::move(t));
  return types;
}

const ControllerTypeInfo& TypeOf(const ControllerConfig& c) {
  const ControllerTypeInfo* t = FindControllerType(c.type);
  if (!t) throw std::invalid_argument("controller '" + c.name + "': unknown type '" + c.type + "'");
  return *t;
}

template <typename F>
auto WithMember(const ControllerKey& key, F&& f) {
  return std::visit(std::forward<F>(f), key.member);
}

}  // namespace

const ControllerKey* ControllerTypeInfo::FindKey(std::string_view key) const {
  for (const ControllerKey& k : keys)
    if (key == k.name) return &k;
  return nullptr;
}

const std::vector<ControllerTypeInfo>& ControllerTypes() {
  static const std::vector<ControllerTypeInfo> types = BuiltInControllerTypes();
  return types;
}

const ControllerTypeInfo* FindControllerType(std::string_view name) {
  for (const ControllerTypeInfo& t : ControllerTypes())
    if (t.name == name) return &t;
  return nullptr;
}

std::vector<std::string> ControllerTypeNames() {
  std::vector<std::string> names;
  for (const ControllerTypeInfo& t : ControllerTypes()) names.push_back(t.name);
  return names;
}

bool IsResetType(std::string_view name) {
  const ControllerTypeInfo* t = FindControllerType(name);
  return t && t->resets;
}

double ControllerConfig::EffectiveKcl() const { return HasKey("K_Cl") ? k_cl : 0.0; }

bool ControllerConfig::HasKey(std::string_view key) const {
  const ControllerTypeInfo* t = FindControllerType(type);
  return t && t->FindKey(key);
}

double ControllerConfig::Get(std::string_view key) const {
  const ControllerKey* k = TypeOf(*this).FindKey(key);
  if (!k) throw std::invalid_argument("controller '" + name + "' (type " + type + ") has no key '" + std::string(key) + "'");
  return WithMember(*k, [this](auto member) { return static_cast<double>(this->*member); });
}

void ControllerConfig::Set(std::string_view key, double value) {
  const ControllerKey* k = TypeOf(*this).FindKey(key);
  if (!k) throw std::invalid_argument("controller '" + name + "' (type " + type + ") has no key '" + std::string(key) + "'");
  WithMember(*k, [this, value](auto member) {
    using T = std::remove_reference_t<decltype(this->*member)>;
    this->*member = static_cast<T>(value);
  });
}

std::string ControllerConfig::ExplainUnknownKey(const std::string& key) const {
  std::string types;
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    if (t.FindKey(key)) types += (types.empty() ? "" : ", ") + t.name;
  }
  if (types.empty()) return "";
  // The reader asks before it has read `name` (only `type` is read first),
  // so the message names the type, not the controller (file:line does).
  return key + " applies only to " + types + ", not to type " + type;
}

bool CheckControllerConfig(const ControllerConfig& c, std::string* error) {
  const ControllerTypeInfo* t = FindControllerType(c.type);
  if (!t) {
    if (error) *error = "controller '" + c.name + "': unknown type '" + c.type + "'";
    return false;
  }
  // The rule of the schema's validator, key by key in declaration order
  // (the same words as ControllerConfig::IsValid).
  std::string why;
  for (const ControllerKey& key : t->keys) {
    const double v = WithMember(key, [&c](auto member) { return static_cast<double>(c.*member); });
    if (key.spec.range.Contains(v) && std::isfinite(v)) continue;
    why += (why.empty() ? "" : "; ") + std::string(key.name) + " = " + YamlNumber(v) + " must be " +
           (key.spec.range.IsAny() ? std::string("finite") : key.spec.range.Describe());
  }
  if (why.empty()) return true;
  if (error) *error = "controller '" + c.name + "': " + why;
  return false;
}

std::unique_ptr<Controller> MakeController(const ControllerConfig& config, double sample_time) {
  std::string error;
  if (!CheckControllerConfig(config, &error)) throw std::invalid_argument(error);
  if (!(sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
  return TypeOf(config).make(config, sample_time);
}

}  // namespace cleggtune
