#!/usr/bin/env python3
"""The paper's closed loop from Python through ctypes: each named controller
of a study file runs 40 s against a tiny kinematic platform of this script's
own, through the C API of include/cleggtune/runtime.h, with the paper's
disturbance over [15, 15.5) s, and the IAE is printed (the same plant and
operations as examples/paper_loop.c, so the same numbers).

    paper_loop.py LIBRARY STUDY [CONTROLLER...]

LIBRARY is libcleggtune_c.so (the runtime with the study loader)."""
import ctypes
import math
import sys


DISTURBANCE = (0.3, 0.5, 0.3, -0.3, 0.3)


def bind(path):
    lib = ctypes.CDLL(path)
    dbl = ctypes.POINTER(ctypes.c_double)
    lib.cleggtune_controller_load.restype = ctypes.c_void_p
    lib.cleggtune_controller_load.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.cleggtune_controller_step.restype = ctypes.c_int
    lib.cleggtune_controller_step.argtypes = [ctypes.c_void_p, dbl, dbl, dbl, dbl]
    lib.cleggtune_controller_reference.restype = None
    lib.cleggtune_controller_reference.argtypes = [ctypes.c_void_p, ctypes.c_double, dbl, dbl]
    lib.cleggtune_controller_sample_time.restype = ctypes.c_double
    lib.cleggtune_controller_sample_time.argtypes = [ctypes.c_void_p]
    lib.cleggtune_controller_free.restype = None
    lib.cleggtune_controller_free.argtypes = [ctypes.c_void_p]
    return lib


def end_effector(q):
    r = 0.25 * math.cos(q[4]) + 0.25 * math.cos(q[4] + q[5])
    return (q[0] + 0.13 * math.cos(q[2]) + math.cos(q[3] + q[2]) * r,
            q[1] + 0.13 * math.sin(q[2]) + math.sin(q[3] + q[2]) * r,
            0.6 + 0.25 * math.sin(q[4]) + 0.25 * math.sin(q[4] + q[5]))


def run(lib, study, name):
    error = ctypes.create_string_buffer(512)
    c = lib.cleggtune_controller_load(study.encode(), name.encode() if name else None, error, len(error))
    if not c:
        sys.exit("paper_loop.py: " + error.value.decode())
    q = (ctypes.c_double * 6)(0.0, 0.0, 0.0, 0.0, 0.7853981633974483, -1.5707963267948966)
    h_ref, v_ref, command = (ctypes.c_double * 3)(), (ctypes.c_double * 3)(), (ctypes.c_double * 5)()
    ts = lib.cleggtune_controller_sample_time(c)
    n = int(math.floor(40.0 / ts + 0.5))
    iae = 0.0
    try:
        for k in range(n):
            lib.cleggtune_controller_reference(c, k * ts, h_ref, v_ref)
            if lib.cleggtune_controller_step(c, q, h_ref, v_ref, command) != 0:
                sys.exit("paper_loop.py: step %d refused its input" % k)
            h = end_effector(q)
            iae += math.sqrt(sum((h_ref[i] - h[i]) ** 2 for i in range(3))) * ts
            if 1500 <= k < 1550:  # the paper's disturbance on [15, 15.5) s
                for i in range(5):
                    command[i] += DISTURBANCE[i]
            # The kinematic platform (examples/paper_loop.c's advance).
            u, omega = command[0], command[1]
            q[0] += ts * (u * math.cos(q[2]) - 0.13 * omega * math.sin(q[2]))
            q[1] += ts * (u * math.sin(q[2]) + 0.13 * omega * math.cos(q[2]))
            q[2] += ts * omega
            for i in range(3):
                q[3 + i] += ts * command[2 + i]
    finally:
        lib.cleggtune_controller_free(c)
    print("%s: IAE %.6g m s over %d samples" % (name or "(first)", iae, n))


def main(argv):
    if len(argv) < 3:
        sys.exit("usage: paper_loop.py LIBRARY STUDY [CONTROLLER...]")
    lib = bind(argv[1])
    for name in argv[3:] or [None]:
        run(lib, argv[2], name)


if __name__ == "__main__":
    main(sys.argv)
