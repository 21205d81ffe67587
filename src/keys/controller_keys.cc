// The key declaration of ControllerConfig over the schema's archives (the
// strict YAML reader, the writer, the validator, the docs, JSON) and
// IsValid through it. Outside control/: the controller runtime
// (docs/runtime.md) carries no reader; its own check is
// CheckControllerConfig (control/controller.h).
#include "cleggtune/control/controller.h"

#include <string>
#include <variant>

#include "schema/archives.h"
#include "schema/json_archive.h"

namespace cleggtune {

template <typename Archive>
void ControllerConfig::Serialize(Archive* a) {
  a->Visit("name", &name, Key().Doc("unique name (results and `tune:` refer to it; it names the log files)"));
  a->Visit("type", &type, Key().Choices(ControllerTypeNames()).Doc("the controller type (see the types' table)"));
  const ControllerTypeInfo* t = FindControllerType(type);
  if (!t) return;  // the reader reported it; IsValid reports it
  for (const ControllerKey& key : t->keys) {
    std::visit([&](auto member) { a->Visit(key.name, &(this->*member), key.spec); }, key.member);
  }
}
CLEGGTUNE_SERIALIZE(ControllerConfig);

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

}  // namespace cleggtune
