"""A script carried in a link: the playground's "share" and the gallery's "open in the playground".

Input: a script's text and the playground's address.
Knows: the link's form, ``ADDRESS#mdl=DATA``: DATA is the script's UTF-8 bytes, raw-deflated
(RFC 1951, as the browser's ``CompressionStream("deflate-raw")`` makes and reads it), in
base64url without padding. The script is in the fragment, which a browser never sends to a
server: it is stored nowhere. A link longer than ``MAX_LINK`` characters is refused: every
current browser takes that much (RFC 9110 asks for at least 8,000; Chrome on Android shows
8,192), and much longer links break in mail and chat.
Output: the link, or ``LinkTooLong`` saying how long it would be; the script from a link.
"""

from __future__ import annotations

import base64
import zlib

from moviola.errors import MoviolaError

MAX_LINK = 8000
PREFIX = "#mdl="


class LinkTooLong(MoviolaError):
    """The script does not fit in a link a browser takes."""


def fragment(text: str) -> str:
    """``#mdl=…`` carrying ``text``."""
    packer = zlib.compressobj(9, zlib.DEFLATED, -15)  # raw deflate: no zlib header
    data = packer.compress(text.encode("utf-8")) + packer.flush()
    return PREFIX + base64.urlsafe_b64encode(data).decode("ascii").rstrip("=")


def link(address: str, text: str) -> str:
    """``address`` (the playground's, without a fragment) with ``text`` in its fragment, or
    ``LinkTooLong``."""
    out = address.split("#", 1)[0] + fragment(text)
    if len(out) > MAX_LINK:
        raise LinkTooLong(f"the script is too long for a link: {len(out)} characters, and "
                          f"browsers take {MAX_LINK}; share the file instead")
    return out


def script_of(url: str) -> str:
    """The script a link made by ``link`` carries (ValueError if it carries none)."""
    _, found, data = url.partition(PREFIX)
    if not found:
        raise ValueError("the link carries no script (no #mdl= in it)")
    raw = base64.urlsafe_b64decode(data + "=" * (-len(data) % 4))
    return zlib.decompress(raw, -15).decode("utf-8")
