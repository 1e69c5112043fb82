"""ctypes declarations of librdsph's C API (include/rdsph/rdsph.h) and of
the model descriptor (include/rdsph/model.h).  Private: use rdsph.Case,
rdsph.Simulation and rdsph.Model."""
import ctypes as C
import ctypes.util
import glob
import os

# ---- the library ----


def _candidates():
    env = os.environ.get("RDSPH_LIBRARY")
    if env:
        yield env
    here = os.path.dirname(os.path.abspath(__file__))
    # installed: PREFIX/share/rdsph/python/rdsph -> PREFIX/lib*/.../librdsph.so.0
    prefix = os.path.normpath(os.path.join(here, "..", "..", "..", ".."))
    for pat in ("lib/*/librdsph.so.0", "lib/librdsph.so.0", "lib64/librdsph.so.0"):
        yield from sorted(glob.glob(os.path.join(prefix, pat)))
    # the source tree's tools/python: its build directory
    src = os.path.normpath(os.path.join(here, "..", "..", ".."))
    for b in ("build", "builddir", "_build"):
        yield os.path.join(src, b, "core", "librdsph.so.0")
    found = ctypes.util.find_library("rdsph")
    if found:
        yield found


def _load():
    tried = []
    for p in _candidates():
        tried.append(p)
        if os.path.exists(p) or not os.path.isabs(p):
            try:
                return C.CDLL(p), p
            except OSError:
                continue
    raise ImportError("librdsph.so.0 not found (tried %s): build rdsph (meson compile -C build), "
                      "install it, or set RDSPH_LIBRARY to its path" % ", ".join(tried))


lib, path = _load()

# ---- the model descriptor (rdsph/model.h) ----

RDSPH_MODEL_ABI = 2
RDSPH_MODEL_WALL, RDSPH_MODEL_BULK = 0, 1
RDSPH_READS_C, RDSPH_READS_G = 1, 2
MAX_SLOTS = 16


class Slot(C.Structure):
    _fields_ = [("name", C.c_char_p), ("reads", C.c_uint), ("doc", C.c_char_p)]


class Param(C.Structure):
    _fields_ = [("name", C.c_char_p), ("unit", C.c_char_p), ("default", C.c_double),
                ("required", C.c_int), ("min", C.c_double), ("max", C.c_double),
                ("doc", C.c_char_p)]


class Env(C.Structure):
    _fields_ = [("t", C.c_double), ("x", C.POINTER(C.c_double))]


class Law(C.Structure):
    _fields_ = [("name", C.c_char_p), ("wc", C.POINTER(C.c_double)),
                ("wg", C.POINTER(C.c_double)), ("doc", C.c_char_p)]


DP = C.POINTER(C.c_double)
RATES = C.CFUNCTYPE(C.c_int, DP, C.POINTER(Env), C.c_size_t, DP, DP, DP, DP)
RATES_JAC = C.CFUNCTYPE(C.c_int, DP, C.POINTER(Env), C.c_size_t, DP, DP, DP, DP, DP, DP)
VALIDATE = C.CFUNCTYPE(C.c_int, DP, C.c_char_p, C.c_size_t)
VOIDP = C.c_void_p


class Model(C.Structure):
    _fields_ = [("abi", C.c_uint), ("struct_size", C.c_size_t), ("name", C.c_char_p),
                ("version", C.c_char_p), ("summary", C.c_char_p), ("nslots", C.c_int),
                ("slots", C.POINTER(Slot)), ("nparams", C.c_int), ("params", C.POINTER(Param)),
                ("coupling", C.POINTER(C.c_ubyte)), ("source", VOIDP), ("jacobian", VOIDP),
                ("equilibrium", VOIDP), ("validate", VALIDATE), ("domain", VOIDP),
                ("kind", C.c_int), ("roles", C.POINTER(C.c_ubyte)),
                ("coupling_j", C.POINTER(C.c_ubyte)), ("coupling_r", C.POINTER(C.c_ubyte)),
                ("rates", RATES), ("rates_jacobian", RATES_JAC), ("nlaws", C.c_int),
                ("laws", C.POINTER(Law)), ("sinks", C.POINTER(C.c_ubyte)), ("inputs", C.c_uint)]


# ---- the API (rdsph/rdsph.h) ----


class Error(C.Structure):
    _fields_ = [("code", C.c_int), ("message", C.c_char * 4096)]


class Grid(C.Structure):
    _fields_ = [("dim", C.c_int), ("shape", C.c_size_t * 3), ("lo", C.c_size_t * 3),
                ("n", C.c_size_t * 3), ("dx", C.c_double), ("origin", C.c_double * 3),
                ("volume", C.c_double)]


class PlanInfo(C.Structure):
    _fields_ = [("particles", C.c_size_t), ("memory_bytes", C.c_double), ("dt", C.c_double),
                ("dt_limit", C.c_char_p), ("steps", C.c_long), ("seconds", C.c_double)]


class Balance(C.Structure):
    _fields_ = [("bulk", C.c_double), ("surface", C.c_double), ("initial", C.c_double),
                ("inflow", C.c_double), ("converted", C.c_double), ("error", C.c_double)]


def _fn(name, res, *args):
    f = getattr(lib, name)
    f.restype, f.argtypes = res, list(args)
    return f


V, I, D, S, L = C.c_void_p, C.c_int, C.c_double, C.c_char_p, C.c_long
PP = C.POINTER(C.c_void_p)
_fn("rdsph_version", S)
_fn("rdsph_context_new", V)
_fn("rdsph_context_free", None, V)
_fn("rdsph_context_error", C.POINTER(Error), V)
_fn("rdsph_context_set_plugin_path", I, V, S)
_fn("rdsph_context_set_threads", I, V, I)
_fn("rdsph_context_set_cache_dir", I, V, S)
_fn("rdsph_context_interrupt", None, V)
_fn("rdsph_context_share_geometry", I, V, I)
_fn("rdsph_context_geometry_builds", L, V)
_fn("rdsph_context_register_model", I, V, C.POINTER(Model))
_fn("rdsph_context_check_model", I, V, S, C.POINTER(C.c_void_p))
_fn("rdsph_case_open", I, V, S, C.POINTER(C.c_char_p), I, PP)
_fn("rdsph_case_open_string", I, V, S, S, C.POINTER(C.c_char_p), I, PP)
_fn("rdsph_case_close", None, V)
_fn("rdsph_case_resolved", S, V)
_fn("rdsph_case_dimension", I, V)
_fn("rdsph_case_end_time", D, V)
_fn("rdsph_case_output_times", DP, V, C.POINTER(C.c_int))
_fn("rdsph_case_nspecies", I, V)
_fn("rdsph_case_species", S, V, I)
_fn("rdsph_case_nphases", I, V)
_fn("rdsph_case_phase", S, V, I)
_fn("rdsph_case_ninterfaces", I, V)
_fn("rdsph_case_interface", S, V, I)
_fn("rdsph_sim_create", I, V, V, PP)
_fn("rdsph_sim_destroy", None, V)
_fn("rdsph_sim_plan", C.c_void_p, V)
_fn("rdsph_sim_plan_info", None, V, C.POINTER(PlanInfo))
_fn("rdsph_sim_advance", I, V, D)
_fn("rdsph_sim_time", D, V)
_fn("rdsph_sim_steps", L, V)
_fn("rdsph_sim_error", S, V)
_fn("rdsph_sim_grid", None, V, C.POINTER(Grid))
_fn("rdsph_sim_concentration", DP, V, S)
_fn("rdsph_sim_phases", C.POINTER(C.c_ubyte), V)
_fn("rdsph_sim_soluble", I, V, S, C.POINTER(C.c_ubyte))
_fn("rdsph_sim_volumes", None, V, S, DP)
_fn("rdsph_sim_band", C.POINTER(C.c_long), V, S, C.POINTER(C.c_size_t), C.POINTER(DP))
_fn("rdsph_sim_surface", DP, V, S, S, C.c_char)
_fn("rdsph_sim_refresh", I, V)
_fn("rdsph_sim_mass_balance", I, V, S, C.POINTER(Balance))
_fn("rdsph_sim_write", I, V, S)
_fn("rdsph_sim_restart", I, V, S)
_fn("rdsph_sim_close_output", I, V)
_fn("rdsph_cli_main", I, I, C.POINTER(C.c_char_p))
libc = C.CDLL(None)
libc.free.argtypes = [C.c_void_p]
libc.free.restype = None
libc.fflush.argtypes = [C.c_void_p]
libc.fflush.restype = C.c_int
