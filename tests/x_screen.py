"""A virtual X screen for GUI tests: Xvfb on a display number it picks itself, and a
screenshot of its whole screen as an RGB array, read through libX11 (which every machine
that can open a PyBullet window has), so no screenshot tool is needed."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import select
import shutil
import subprocess
from collections.abc import Iterator

import numpy as np

#: The virtual screen: PyBullet's window is 1024 x 768, so it fills the screen.
SCREEN = "1024x768x24"
#: How long (s) Xvfb may take to say which display it took.
START_TIMEOUT = 10.0
#: XGetImage's plane mask for every plane, and its ZPixmap format.
_ALL_PLANES = 0xFFFFFFFF
_ZPIXMAP = 2


def xvfb_binary() -> str | None:
    """The Xvfb binary on PATH, or None where there is none."""
    return shutil.which("Xvfb")


@contextlib.contextmanager
def virtual_screen() -> Iterator[str]:
    """Run Xvfb on a free display number for the block; yields its DISPLAY (":N")."""
    binary = xvfb_binary()
    if binary is None:
        raise RuntimeError("no Xvfb binary on PATH")
    read, write = os.pipe()
    proc = subprocess.Popen(
        [binary, "-displayfd", str(write), "-screen", "0", SCREEN, "-nolisten", "tcp"],
        pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    os.close(write)
    try:
        ready, _, _ = select.select([read], [], [], START_TIMEOUT)
        number = os.read(read, 64).decode().strip() if ready else ""
        if not number.isdigit():
            raise RuntimeError(f"Xvfb did not start (exit status {proc.poll()})")
        yield f":{number}"
    finally:
        os.close(read)
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


class _XImage(ctypes.Structure):
    """The leading fields of Xlib's XImage, up to the colour masks."""

    _fields_ = [
        ("width", ctypes.c_int),
        ("height", ctypes.c_int),
        ("xoffset", ctypes.c_int),
        ("format", ctypes.c_int),
        ("data", ctypes.POINTER(ctypes.c_ubyte)),
        ("byte_order", ctypes.c_int),
        ("bitmap_unit", ctypes.c_int),
        ("bitmap_bit_order", ctypes.c_int),
        ("bitmap_pad", ctypes.c_int),
        ("depth", ctypes.c_int),
        ("bytes_per_line", ctypes.c_int),
        ("bits_per_pixel", ctypes.c_int),
        ("red_mask", ctypes.c_ulong),
        ("green_mask", ctypes.c_ulong),
        ("blue_mask", ctypes.c_ulong),
    ]


def _xlib() -> ctypes.CDLL:
    """libX11 with the signatures of the calls a screenshot makes."""
    name = ctypes.util.find_library("X11")
    if name is None:
        raise RuntimeError("no libX11 to read the screen with")
    x = ctypes.CDLL(name)
    x.XOpenDisplay.restype, x.XOpenDisplay.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    x.XDefaultRootWindow.restype = ctypes.c_ulong
    x.XDefaultRootWindow.argtypes = [ctypes.c_void_p]
    for size in (x.XDisplayWidth, x.XDisplayHeight):
        size.restype, size.argtypes = ctypes.c_int, [ctypes.c_void_p, ctypes.c_int]
    x.XGetImage.restype = ctypes.POINTER(_XImage)
    x.XGetImage.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_int,
                            ctypes.c_uint, ctypes.c_uint, ctypes.c_ulong, ctypes.c_int]  # fmt: skip
    x.XDestroyImage.argtypes = [ctypes.POINTER(_XImage)]
    x.XCloseDisplay.argtypes = [ctypes.c_void_p]
    return x


def _channel(pixels: np.ndarray, mask: int) -> np.ndarray:
    """One 8-bit colour channel of 32-bit pixels, by its mask."""
    shift = (mask & -mask).bit_length() - 1
    return ((pixels & mask) >> shift).astype(np.uint8)


def screenshot(display: str) -> np.ndarray:
    """The whole screen of ``display`` as an (height, width, 3) uint8 RGB array."""
    x = _xlib()
    dpy = x.XOpenDisplay(display.encode())
    if not dpy:
        raise RuntimeError(f"cannot open X display {display}")
    try:
        w, h = x.XDisplayWidth(dpy, 0), x.XDisplayHeight(dpy, 0)
        image = x.XGetImage(dpy, x.XDefaultRootWindow(dpy), 0, 0, w, h, _ALL_PLANES, _ZPIXMAP)
        if not image:
            raise RuntimeError(f"cannot read the screen of {display}")
        try:
            im = image.contents
            if im.bits_per_pixel != 32:
                raise RuntimeError(f"expected 32-bit pixels, got {im.bits_per_pixel}")
            raw = np.ctypeslib.as_array(im.data, shape=(im.height * im.bytes_per_line,))
            rows = raw.reshape(im.height, im.bytes_per_line)[:, : 4 * im.width]
            order = "<u4" if im.byte_order == 0 else ">u4"  # LSBFirst, or MSBFirst
            pixels = rows.copy().view(order).astype(np.int64)
            masks = (im.red_mask, im.green_mask, im.blue_mask)
            return np.dstack([_channel(pixels, m) for m in masks])
        finally:
            x.XDestroyImage(image)
    finally:
        x.XCloseDisplay(dpy)
