// Private: the exact serialisation (common/byte_codec.h) of closed-loop
// results and the analyses' records, for the jobs of a task list that run
// on another rank of a distributed reproduction (exec/task_list.h).
// Every field is coded: a field added to one of these structs must be added
// here too, or the ranks that did not run a job would see its default.
#pragma once

#include "cleggtune/analysis/run_record.h"
#include "cleggtune/analysis/stability.h"
#include "cleggtune/common/byte_codec.h"
#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

void Code(ByteCodec& c, Metrics& m);
void Code(ByteCodec& c, IntegratorStats& s);
void Code(ByteCodec& c, RunLog& log);
void Code(ByteCodec& c, RunTail& tail);
void Code(ByteCodec& c, RunResult& r);
void Code(ByteCodec& c, RunRecord& r);
void Code(ByteCodec& c, StabilityMode& m);
void Code(ByteCodec& c, StabilityResult& r);

}  // namespace cleggtune
