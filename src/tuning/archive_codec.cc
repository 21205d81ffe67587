#include "tuning/archive_codec.h"

namespace cleggtune::tuning {

void Code(ByteCodec& c, Evaluation& e) { CodeAll(c, e.completed, e.status, e.progress, e.metrics, e.message, e.exceeded); }

void Code(ByteCodec& c, ArchiveEntry& e) {
  CodeAll(c, e.x, e.parameters, e.evaluation, e.objectives, e.feasible, e.violation, e.subproblem, e.replayed);
}

}  // namespace cleggtune::tuning
