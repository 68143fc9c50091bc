"""A scene file's text as read once: :class:`SceneSource` (path, text, SHA-256).

A scene is only ever built from a :class:`SceneSource`: the command reads the file
once, and what it analyses, what it sends to the workers of a sweep and the SHA-256
its manifest records are that one reading. A file edited or replaced afterwards is
never read again, so a run cannot mix two scenes. The path stays for messages and
for the files the scene names relative to its folder (URDFs, trajectory files).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from jampin.exceptions import SceneFileError, SceneTextError


def text_sha256(text: str) -> str:
    """The SHA-256 (hex) of ``text`` encoded as UTF-8: the file's bytes, for a text read by :meth:`SceneSource.read`."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class SceneSource:
    """The text of a scene file and the SHA-256 of the bytes it was decoded from.

    Attributes:
        path: the file the text was read from (messages; relative paths inside it).
        text: the file's content, decoded as UTF-8 (the bytes exactly: UTF-8 is lossless).
        sha256: the SHA-256 of the bytes read, as hex.
    """

    path: Path
    text: str = field(repr=False)
    sha256: str

    @classmethod
    def read(cls, path: str | Path) -> SceneSource:
        """Read ``path`` once: its bytes, their SHA-256 and their text.

        Raises:
            SceneFileError: the file cannot be read, or is not UTF-8 (so not TOML).
        """
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as error:
            raise SceneFileError(path, "", f"cannot be read ({error.strerror or error})") from None
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as error:
            raise SceneFileError(path, "", f"is not valid TOML: {error}") from None
        return cls(path, text, hashlib.sha256(data).hexdigest())

    @classmethod
    def of_text(cls, text: str, path: str | Path) -> SceneSource:
        """A scene text not read from a file (e.g. made by a program), as if read from ``path``."""
        return cls(Path(path), text, text_sha256(text))

    def check(self) -> None:
        """Refuse a text whose SHA-256 is not :attr:`sha256`.

        Raises:
            SceneTextError: the text was altered after it was read.
        """
        actual = text_sha256(self.text)
        if actual != self.sha256:
            raise SceneTextError(self.path, self.sha256, actual)
