// Private: the exact serialisation (common/byte_codec.h) of evaluations and
// archive entries, for the results of a front search's tasks that run on
// another rank of a distributed study (exec/task_executor.h).
#pragma once

#include "cleggtune/common/byte_codec.h"
#include "cleggtune/tuning/front_search.h"

namespace cleggtune::tuning {

void Code(ByteCodec& c, Evaluation& e);
void Code(ByteCodec& c, ArchiveEntry& e);

}  // namespace cleggtune::tuning
