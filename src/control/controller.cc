#include "cleggtune/control/controller.h"

#include <sstream>
#include <stdexcept>

#include "cleggtune/control/smc.h"
#include "cleggtune/control/super_twisting_smc.h"
#include "schema/archives.h"
#include "schema/json_archive.h"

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

template <typename Archive>
void ControllerConfig::Serialize(Archive* a) {
  a->Visit("name", &name, Key().Doc("unique name (results and `tune:` refer to it; it names the log files)"));
  a->Visit("type", &type, Key().Choices(ControllerTypeNames()).Doc("the controller type (see the types' table)"));
  const ControllerTypeInfo* t = FindControllerType(type);
  if (!t) return;  // the reader reported it; IsValid reports it
  for (const ControllerKey& key : t->keys) {
    WithMember(key, [&](auto member) { a->Visit(key.name, &(this->*member), key.spec); });
  }
}
CLEGGTUNE_SERIALIZE(ControllerConfig);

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

bool ControllerConfig::IsValid(std::string* error) const {
  if (!FindControllerType(type)) {
    if (error) *error = "controller '" + name + "': unknown type '" + type + "'";
    return false;
  }
  std::string why;
  if (config::ValidateStruct(*this, "", &why)) return true;
  if (error) *error = "controller '" + name + "': " + why;
  return false;
}

std::unique_ptr<Controller> MakeController(const ControllerConfig& config, double sample_time) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument(error);
  if (!(sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
  return TypeOf(config).make(config, sample_time);
}

}  // namespace cleggtune
