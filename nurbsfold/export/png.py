"""PNG files (ISO/IEC 15948) from pixel arrays, written directly: 8-bit RGB, or RGBA when a pixel
is not opaque; the rows unfiltered (filter type 0) and deflated by zlib at its fastest level; the
resolution in a ``pHYs`` chunk and any text (``Software`` ...) in ``tEXt`` chunks.

A rendered drawing (flat colours, thin lines) deflates about as small unfiltered at level 1 as
with PIL's adaptive row filters (a tripod's preview: 0.37 MB against PIL's 0.43 MB) in a fifth of
the time: the filters' trials per row are most of PIL's encoding.

Examples
--------
>>> import io
>>> import numpy as np
>>> from PIL import Image
>>> pixels = np.zeros((2, 3, 4), np.uint8)
>>> pixels[..., 0], pixels[..., 3] = 200, 255          # opaque red: written as RGB
>>> with Image.open(io.BytesIO(png_bytes(pixels, dpi=150, text={"Software": "nurbsfold"}))) as im:
...     im.mode, im.size, np.asarray(im)[1, 2].tolist(), round(im.info["dpi"][0]), im.info["Software"]
('RGB', (3, 2), [200, 0, 0], 150, 'nurbsfold')
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from ..errors import InputError

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_bytes(pixels, *, dpi: float | None = None, text: dict | None = None) -> bytes:
    """The PNG file of ``pixels``, an (height, width, 3 or 4) array of 8-bit RGB(A) values (an
    alpha channel that is 255 everywhere is left out); ``dpi`` is written as the resolution,
    ``text`` (Latin-1 keys and values) as ``tEXt`` chunks."""
    a = np.asarray(pixels)
    if a.ndim != 3 or a.shape[2] not in (3, 4) or a.dtype != np.uint8 or 0 in a.shape:
        raise InputError(f"pixels: expected a non-empty (height, width, 3 or 4) uint8 array, got "
                         f"{a.dtype} {a.shape}")
    if a.shape[2] == 4 and bool((a[..., 3] == 255).all()):
        a = a[..., :3]
    height, width, channels = a.shape
    rows = np.zeros((height, 1 + width * channels), np.uint8)        # each row: filter type 0, pixels
    rows[:, 1:] = a.reshape(height, -1)
    chunks = [_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6 if channels == 4 else 2, 0, 0, 0))]
    if dpi:
        per_metre = int(round(dpi / 0.0254))
        chunks.append(_chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)))
    for key, value in (text or {}).items():
        chunks.append(_chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1")))
    chunks.append(_chunk(b"IDAT", zlib.compress(rows.tobytes(), 1)))
    chunks.append(_chunk(b"IEND", b""))
    return SIGNATURE + b"".join(chunks)
