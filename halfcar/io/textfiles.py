"""Reading the text files users give (scenarios, road profiles).

UTF-8, with or without the byte-order mark that spreadsheets and some
editors write; anything else gets a message saying what the file is and
what to do, never a decoding traceback.
"""

import codecs


class TextFileError(ValueError):
    """A file is not readable UTF-8 text: ``path`` and ``reason`` (the
    message is ``"PATH: REASON"``)."""

    def __init__(self, path, reason):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


def read_text(path):
    """The text of ``path`` (UTF-8, a leading BOM removed).

    Raises
    ------
    TextFileError
        Not UTF-8 (UTF-16/32 named as such), binary, or unreadable (the OS
        reason).
    """
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except IsADirectoryError:
        raise TextFileError(path, "is a folder, not a file") from None
    except OSError as err:
        raise TextFileError(path, f"cannot read: {err.strerror}") from None
    for bom, name in ((codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
                      (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16")):
        if data.startswith(bom) and not data.startswith(codecs.BOM_UTF8):
            raise TextFileError(path, f"is {name} text; save it as UTF-8")
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):]
    if b"\x00" in data:
        raise TextFileError(path, "is not a text file (it holds NUL bytes); expected UTF-8 "
                            "text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise TextFileError(path, f"is not UTF-8 text (byte 0x{data[err.start]:02x} at "
                            f"offset {err.start}); save it as UTF-8") from None
