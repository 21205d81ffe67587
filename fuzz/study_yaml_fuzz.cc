// libFuzzer target: a study file (the YAML reader with file:line messages,
// the composition of scenario: / plant: files, and the study schema with its
// controllers). The document is read as if it were a file of studies/
// (CLEGGTUNE_SOURCE_DIR/studies/fuzz_input.yaml, never written), so that
// `scenario: paper.yaml` composes it with the committed study as a user's
// would be. The keys that tune and reproduce add are allowed beside the
// study's. A study that is accepted must also read back from the YAML that
// ToYaml writes of it (the writer and the reader walk one key declaration).
// Seeds: studies/*.yaml and tuning/*.yaml.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "schema/yaml_reader.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cleggtune;
  static const std::string label = std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/fuzz_input.yaml";
  const std::vector<std::string> extra = {"tuning", "tune", "reproduce"};
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<StudyConfig> study;
  fuzz::Tolerant([&] { study = ReadStudyConfig(ParseStudyDocument(text, label), extra); });
  if (!study) return 0;
  try {
    const std::string written = ToYaml(*study);
    (void)ReadStudyConfig(ParseStudyDocument(written, label), extra);
  } catch (const std::exception& e) {
    fuzz::Finding("an accepted study does not read back from its ToYaml text:", &e);
  }
  return 0;
}
