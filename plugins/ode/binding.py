"""A direct ctypes binding to the system's ODE (``libode.so``), only the calls the backend makes.

Loaded on first use (:func:`load`), never at import: the plugin registers without ODE, and
the backend's factory then says in one line what to install (:class:`OdeMissing`).

Why not the ``ode-python`` package: it picks dReal's precision from the Python build rather
than from the library, and some of its calls cost many times what a direct ctypes call with
declared ``argtypes`` costs. Here dReal's width is checked against the
library itself (``dCheckConfiguration("ODE_double_precision")``), and every function gets
its ``argtypes``/``restype`` once.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import threading
from ctypes import POINTER, Structure, c_char_p, c_double, c_int, c_uint, c_ulong, c_void_p

from morphdev.config import ConfigError

#: Where Debian and Ubuntu put the runtime library (package libode8; libode-dev adds libode.so).
DEBIAN_PATHS = ("/usr/lib/x86_64-linux-gnu/libode.so.8", "/usr/lib/aarch64-linux-gnu/libode.so.8")
#: The one line a user gets without ODE.
INSTALL_HINT = ("sim=ode needs the ODE library (libode, double precision): on Debian/Ubuntu run "
                "`apt-get install libode-dev` (as root; `make test` and `make run` do it), elsewhere install "
                "ODE 0.16 built with double precision, or point MORPHDEV_LIBODE at libode.so")

dReal = c_double
dVector3 = dReal * 4
dQuaternion = dReal * 4

# enum values of ode/common.h and ode/contact.h (0.16)
dParamLoStop, dParamHiStop, dParamVel, dParamFMax = 0, 1, 2, 5
dContactSoftERP, dContactSoftCFM, dContactApprox1 = 0x008, 0x010, 0x7000
dAllocateMaskAll = 0xFFFFFFFF


class OdeMissing(ImportError, ConfigError):
    """ODE cannot be loaded: one line saying what to install. An ImportError, so that the
    conformance suite skips the backend as it skips a missing Python engine, and a
    ConfigError, so that the command line prints the line (exit 2) instead of a traceback."""


class dMass(Structure):
    _fields_ = [("mass", dReal), ("c", dReal * 4), ("I", dReal * 12)]


class dSurfaceParameters(Structure):
    _fields_ = [("mode", c_int)] + [(n, dReal) for n in (
        "mu", "mu2", "rho", "rho2", "rhoN", "bounce", "bounce_vel", "soft_erp", "soft_cfm",
        "motion1", "motion2", "motionN", "slip1", "slip2")]


class dContactGeom(Structure):
    _fields_ = [("pos", dVector3), ("normal", dVector3), ("depth", dReal), ("g1", c_void_p), ("g2", c_void_p),
                ("side1", c_int), ("side2", c_int)]


class dContact(Structure):
    _fields_ = [("surface", dSurfaceParameters), ("geom", dContactGeom), ("fdir1", dVector3)]


class dJointFeedback(Structure):
    _fields_ = [("f1", dVector3), ("t1", dVector3), ("f2", dVector3), ("t2", dVector3)]


# The sizes ODE 0.16's headers give (checked with a C compiler on x86_64): a mismatch means
# another ABI, where writing these structs would corrupt memory.
_SIZES = {dContact: 248, dContactGeom: 96, dSurfaceParameters: 120, dMass: 136, dJointFeedback: 128}

P = c_void_p  # every ODE id (dWorldID, dBodyID, dJointID, dGeomID, ...) is an opaque pointer
R = POINTER(dReal)
_SIGNATURES = {
    # name: (restype, argtypes)
    "dInitODE2": (c_int, [c_uint]),
    "dAllocateODEDataForThread": (c_int, [c_uint]),
    "dGetConfiguration": (c_char_p, []),
    "dCheckConfiguration": (c_int, [c_char_p]),
    "dRandSetSeed": (None, [c_ulong]),
    "dWorldCreate": (P, []),
    "dWorldDestroy": (None, [P]),
    "dWorldSetGravity": (None, [P, dReal, dReal, dReal]),
    "dWorldSetERP": (None, [P, dReal]),
    "dWorldSetCFM": (None, [P, dReal]),
    "dWorldSetQuickStepNumIterations": (None, [P, c_int]),
    "dWorldSetQuickStepW": (None, [P, dReal]),
    "dWorldSetContactSurfaceLayer": (None, [P, dReal]),
    "dWorldSetMaxAngularSpeed": (None, [P, dReal]),
    "dWorldQuickStep": (c_int, [P, dReal]),
    "dWorldStep": (c_int, [P, dReal]),
    "dBodyCreate": (P, [P]),
    "dBodySetPosition": (None, [P, dReal, dReal, dReal]),
    "dBodySetQuaternion": (None, [P, dQuaternion]),
    "dBodySetMass": (None, [P, POINTER(dMass)]),
    "dBodyGetMass": (None, [P, POINTER(dMass)]),
    "dBodyGetPosition": (R, [P]),
    "dBodyGetQuaternion": (R, [P]),
    "dBodyGetLinearVel": (R, [P]),
    "dBodyGetAngularVel": (R, [P]),
    "dBodyGetRelPointPos": (None, [P, dReal, dReal, dReal, dVector3]),
    "dMassSetZero": (None, [POINTER(dMass)]),
    "dMassSetParameters": (None, [POINTER(dMass)] + [dReal] * 10),
    "dJointCreateHinge": (P, [P, P]),
    "dJointCreateSlider": (P, [P, P]),
    "dJointCreateContact": (P, [P, P, P]),
    "dJointAttach": (None, [P, P, P]),
    "dJointSetHingeAnchor": (None, [P, dReal, dReal, dReal]),
    "dJointSetHingeAxis": (None, [P, dReal, dReal, dReal]),
    "dJointGetHingeAnchor": (None, [P, dVector3]),
    "dJointGetHingeAnchor2": (None, [P, dVector3]),
    "dJointGetHingeAxis": (None, [P, dVector3]),
    "dJointSetHingeParam": (None, [P, c_int, dReal]),
    "dJointGetHingeAngle": (dReal, [P]),
    "dJointSetSliderAxis": (None, [P, dReal, dReal, dReal]),
    "dJointGetSliderAxis": (None, [P, dVector3]),
    "dJointSetSliderParam": (None, [P, c_int, dReal]),
    "dJointGetSliderPosition": (dReal, [P]),
    "dJointSetFeedback": (None, [P, POINTER(dJointFeedback)]),
    "dJointGroupCreate": (P, [c_int]),
    "dJointGroupEmpty": (None, [P]),
    "dJointGroupDestroy": (None, [P]),
    "dSimpleSpaceCreate": (P, [P]),
    "dSpaceDestroy": (None, [P]),
    "dCreatePlane": (P, [P, dReal, dReal, dReal, dReal]),
    "dCreateBox": (P, [P, dReal, dReal, dReal]),
    "dGeomSetBody": (None, [P, P]),
    "dCollide": (c_int, [P, P, c_int, P, c_int]),
}

_lock = threading.Lock()
_lib = None
_path = None
_threads = threading.local()


def _candidates() -> list[str]:
    env = os.environ.get("MORPHDEV_LIBODE")
    if env:
        return [env]
    found = ctypes.util.find_library("ode")
    return [p for p in (found, *DEBIAN_PATHS, "libode.so.8", "libode.so") if p]


def load():
    """The loaded library, its functions declared; ODE initialised (``dInitODE2``, once) and
    its per-thread data allocated for the calling thread. Raises :class:`OdeMissing`."""
    global _lib, _path
    if _lib is None:
        with _lock:
            if _lib is None:
                _lib, _path = _open()
    if not getattr(_threads, "ready", False):
        # ODE keeps collision caches per thread: a thread other than the one that called
        # dInitODE2 must allocate its own before colliding (cheap, and idempotent).
        _lib.dAllocateODEDataForThread(dAllocateMaskAll)
        _threads.ready = True
    return _lib


def _open():
    errors = []
    for name in _candidates():
        try:
            lib = ctypes.CDLL(name)
        except OSError as err:
            errors.append(str(err))
            continue
        try:
            for fn, (restype, argtypes) in _SIGNATURES.items():
                f = getattr(lib, fn)
                f.restype, f.argtypes = restype, argtypes
        except AttributeError as err:
            raise OdeMissing(f"{name} is not ODE 0.16 ({err}); {INSTALL_HINT}") from None
        if not lib.dInitODE2(0):
            raise OdeMissing(f"{name}: dInitODE2 failed; {INSTALL_HINT}")
        if not lib.dCheckConfiguration(b"ODE_double_precision"):
            raise OdeMissing(f"{name} is built with single precision ({lib.dGetConfiguration().decode()}); "
                             f"{INSTALL_HINT}")
        for struct, size in _SIZES.items():
            if ctypes.sizeof(struct) != size:  # pragma: no cover - another ABI
                raise OdeMissing(f"{struct.__name__} is {ctypes.sizeof(struct)} bytes here, ODE 0.16 has {size}")
        return lib, name
    raise OdeMissing(INSTALL_HINT)


def library_path() -> str | None:
    """The file the library was loaded from (None before :func:`load`)."""
    return _path


def version() -> str:
    """ODE's version: the header installed beside the library (libode-dev), else the Debian
    package's (dpkg), else what the library file's name says."""
    import re
    import subprocess

    for header in ("/usr/include/ode/version.h", "/usr/local/include/ode/version.h"):
        try:
            with open(header) as f:
                m = re.search(r'dODE_VERSION\s+"([^"]+)"', f.read())
            if m:
                return m.group(1)
        except OSError:
            pass
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", "libode8"], capture_output=True, text=True,
                             timeout=10)
        m = re.search(r"(\d+\.\d+(?:\.\d+)?)", out.stdout)
        if out.returncode == 0 and m:
            return m.group(1)
    except (OSError, subprocess.SubprocessError):
        pass
    return os.path.basename(os.path.realpath(_path)) if _path else "unknown"
