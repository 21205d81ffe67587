Inner[3] fixed
Inner[] seq
Inner[<=2] bounded
string<=4[2] names
float64 after
================================================================================
MSG: fuzz_msgs/Inner
int32 a
Empty[4294967295] nothing
uint8 b
================================================================================
MSG: fuzz_msgs/Empty
