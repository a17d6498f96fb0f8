"""Offscreen pictures of MuJoCo models (e.g. a kido.mujoco_sim.MujocoSim) as numpy images and PNG files.

Self-contained (numpy, mujoco; matplotlib to write PNGs). Needs an OpenGL backend for offscreen rendering:
MUJOCO_GL=egl (EGL, also with software Mesa on a machine without GPU) or MUJOCO_GL=osmesa; when MUJOCO_GL is
not set, EGL is tried, then OSMesa.
"""

import importlib
import os

import mujoco
import numpy as np


def gl_context(width: int, height: int):
    """A current offscreen OpenGL context: MUJOCO_GL's backend if set, else EGL, then OSMesa."""
    chosen = os.environ.get("MUJOCO_GL", "").lower()
    backends = ([chosen] if chosen in ("egl", "osmesa") else ["glfw"]) if chosen else ["egl", "osmesa"]
    errors = []
    for backend in backends:
        try:
            context = importlib.import_module(f"mujoco.{backend}").GLContext(width, height)
            context.make_current()
            return context
        except Exception as error:  # missing libraries raise ImportError, OSError, AttributeError...
            errors.append(f"{backend}: {type(error).__name__}: {error}")
    raise RuntimeError(f"no OpenGL backend for offscreen rendering ({'; '.join(errors)}). {_INSTALL}")


_INSTALL = (
    "Install EGL with software Mesa (Debian/Ubuntu: apt-get install libegl1 libgl1-mesa-dri) and set "
    "MUJOCO_GL=egl, or OSMesa (apt-get install libosmesa6) and set MUJOCO_GL=osmesa, before Python starts."
)


def render_image(model, data, width: int = 640, height: int = 480, camera=None) -> np.ndarray:
    """An RGB image (height x width x 3, uint8) of MuJoCo data. camera: None (a free camera looking at the
    centre of the bodies), a camera name or id of the model, or a mujoco.MjvCamera."""
    if camera is None:
        camera = mujoco.MjvCamera()
        low, high = (data.xpos[1:].min(axis=0), data.xpos[1:].max(axis=0)) if model.nbody > 1 else (0.0, 0.0)
        camera.lookat[:], size = (low + high) / 2, np.max(high - low)  # the centre and size of the robot
        camera.distance, camera.azimuth, camera.elevation = 2.2 * max(size, 0.3), 135.0, -20.0
    elif not isinstance(camera, mujoco.MjvCamera):
        fixed = mujoco.MjvCamera()
        fixed.type, fixed.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED, model.camera(camera).id
        camera = fixed
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    scene, rect = mujoco.MjvScene(model, maxgeom=10000), mujoco.MjrRect(0, 0, width, height)
    mujoco.mjv_updateScene(model, data, mujoco.MjvOption(), None, camera, mujoco.mjtCatBit.mjCAT_ALL, scene)
    image = np.empty((height, width, 3), dtype=np.uint8)
    context, gpu = gl_context(width, height), None
    try:
        try:
            gpu = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        except mujoco.FatalError as error:  # a backend that loads but has no context (GLFW without a display)
            raise RuntimeError(f"offscreen rendering failed ({error}). {_INSTALL}") from error
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, gpu)
        mujoco.mjr_render(rect, scene, gpu)
        mujoco.mjr_readPixels(image, None, rect, gpu)
    finally:
        if gpu is not None:
            gpu.free()
        context.free()
    return np.flipud(image)


def render(sim, q_pin, path, width: int = 640, height: int = 480, camera=None) -> np.ndarray:
    """Writes a PNG of the pinocchio configuration q_pin and returns the image. sim: a MujocoSim (or
    anything with .model, .data and a .set_state(q_pin) that runs mj_forward); its state becomes q_pin at
    zero velocity."""
    import matplotlib.image

    sim.set_state(q_pin)
    image = render_image(sim.model, sim.data, width, height, camera)
    matplotlib.image.imsave(path, image)
    return image
