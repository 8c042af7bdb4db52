"""Text from a model or a user, made safe to print on a terminal.

A name in an IFC file is anyone's text: an ANSI escape in it would recolour, move the cursor or retitle
the operator's terminal, a carriage return would overwrite the line before it, a right-to-left override
would show the line's words in another order, and a 10 kB name would bury the report. :func:`shown`
writes such characters as Python escapes and cuts a long name, so that what reaches the terminal is
what the file says, visibly.
"""

from __future__ import annotations

import re
import unicodedata

MAX_CHARS = 120  # a name longer than this is cut, saying how long it was

# bidirectional embeddings, overrides and isolates, and the marks (Unicode's "Cf" holds them, with
# the zero-width characters and the soft hyphen, all of which a terminal shows as nothing)
_INVISIBLE = {"Cc", "Cf", "Cs", "Co", "Zl", "Zp"}


def shown(text: str, *, max_chars: int = MAX_CHARS) -> str:
    """``text`` as a terminal should print it: control, format (bidi, zero-width) and separator
    characters written as escapes, and cut to ``max_chars`` characters of the original.

    >>> shown("B-101\\x1b[31m red")
    'B-101\\\\x1b[31m red'
    >>> shown("\\u202eevil")
    '\\\\u202eevil'
    >>> shown("x" * 300, max_chars=5)
    'xxxxx… (300 characters)'
    """
    cut = text if len(text) <= max_chars else text[:max_chars]
    escaped = "".join(_escape(c) if unicodedata.category(c) in _INVISIBLE else c for c in cut)
    return escaped if cut is text else f"{escaped}… ({len(text)} characters)"


def _escape(char: str) -> str:
    return char.encode("unicode_escape").decode("ascii") if ord(char) < 0x10000 else f"\\U{ord(char):08x}"



# the characters that Markdown (CommonMark, and GitHub's tables, strikethrough and maths) may read as
# syntax anywhere in a line: written with a backslash, which CommonMark allows before any ASCII
# punctuation and renders as the character itself
_MARKDOWN = set("\\`*_[]#|~$")
# … and those it reads as syntax at the start of a line (a list, a quote, a heading's underline)
_LEADING = re.compile(r"^(\s*)([-+=]|\d+[.)])")
# the three that start HTML (a tag, a comment, an entity): written as entities, which every Markdown
# renderer shows as the character
_HTML = {"<": "&lt;", ">": "&gt;", "&": "&amp;"}


def markdown_text(text: object, *, max_chars: int = MAX_CHARS) -> str:
    """``text`` (a name from a model or a log, a reason naming one) as inline Markdown or a table
    cell that shows what it says: :func:`shown` first (control, format and separator characters,
    newlines among them, as escapes; cut to ``max_chars``), then every character Markdown or HTML
    would act on (``|`` of a table, backticks, emphasis, links and images, ``#``, a leading list
    marker, tags, entities) escaped. The result is one line, and renders as the text it was, never
    as markup.

    >>> markdown_text("<b>A|B</b>")
    '&lt;b&gt;A\\\\|B&lt;/b&gt;'
    >>> markdown_text("[x](javascript:alert(1)) *em*")
    '\\\\[x\\\\](javascript:alert(1)) \\\\*em\\\\*'
    >>> markdown_text("line\\n# head")
    'line\\\\\\\\n\\\\# head'
    >>> markdown_text("- B-101"), markdown_text("2. floor")
    ('\\\\- B-101', '2\\\\. floor')
    """
    escaped = "".join(_HTML.get(c) or (f"\\{c}" if c in _MARKDOWN else c)
                      for c in shown(str(text), max_chars=max_chars))
    return _LEADING.sub(lambda m: m.group(1) + m.group(2)[:-1] + "\\" + m.group(2)[-1], escaped, count=1)


def plot_text(text: object, max_chars: int = 60) -> str:
    """A model's name in a figure's title or label: control and bidi characters escaped and cut as the
    CLI does (:func:`~bimnav.app.sanitize.shown`), and ``$`` escaped, which matplotlib would read as the start
    of a formula (and refuse the figure if unmatched)."""
    return shown(str(text), max_chars=max_chars).replace("$", r"\$")


# what XML 1.0 allows (its Char production): a name with a BEL or an ESC in it would make a BCF file that no
# tool reads
_NOT_XML = re.compile("[^\t\n\r\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def xml_text(text: object, *, max_chars: int | None = None) -> str:
    """``text`` as XML may hold it: the characters XML 1.0 forbids (C0 controls but tab and newlines,
    surrogates, U+FFFE and U+FFFF) written as escapes, as :func:`shown` writes them, and, with
    ``max_chars``, cut as it cuts. Escaping ``<`` and ``&`` is the XML writer's work.

    >>> xml_text("door\\x07 D1\\x1b")
    'door\\\\x07 D1\\\\x1b'
    >>> xml_text("y" * 50, max_chars=4)
    'yyyy… (50 characters)'
    """
    value = str(text)
    cut = value if max_chars is None or len(value) <= max_chars else value[:max_chars]
    escaped = _NOT_XML.sub(lambda m: _escape(m.group()), cut)
    return escaped if cut is value else f"{escaped}… ({len(value)} characters)"
