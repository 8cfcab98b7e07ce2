"""Reading a study config's YAML text within fixed bounds of size, aliases and nesting.

Every way a config comes in — ``trustscout study validate``/``load`` and the console's
upload, paste and server path — goes through ``decode`` and ``compose`` here, so one
file is refused alike everywhere:

- more than ``MAX_CONFIG_BYTES`` (2 MB) of text;
- bytes that are not UTF-8 (the line of the first bad byte is named);
- aliases (``*name`` repeating an ``&name`` anchor) that together repeat more than
  ``MAX_ALIAS_VALUES`` values, or an alias inside the value it names.  PyYAML shares
  the repeated value, but every later reader (the line map, pydantic) walks it in full,
  so ten lines of nested aliases (the "billion laughs") would otherwise take gigabytes.
  The count is made as each alias is read, with the size of each anchored value
  memoised, so refusing a bomb costs time linear in its text;
- values nothing downstream can hold: a text with a NUL character or a lone surrogate
  (YAML escapes such as ``"\\0"``, ``"\\ud800"``), a number that is not finite
  (``.inf``, ``.nan``, ``1.0e+400``) or a whole number beyond ±2**53 — each refused with
  its line, as a problem of the config, not a crash of whoever reads it.
"""

from __future__ import annotations

import math
import re
from typing import Any

import yaml

MAX_CONFIG_BYTES = 2 << 20  # 2 MiB, the console's upload limit too
MAX_ALIAS_VALUES = 10_000
#: The largest whole number a config may hold (what a browser, JSON and a float hold exactly).
MAX_WHOLE = 2**53
_UNSTORABLE = re.compile("[\x00\ud800-\udfff]")


class TextProblem(ValueError):
    """The text cannot be read as a config; ``line`` is 1-based where known."""

    def __init__(self, message: str, line: int | None = None) -> None:
        super().__init__(message)
        self.line = line


def too_big(size: int) -> TextProblem:
    return TextProblem(
        f"the config is larger than 2 MB (at least {size:,} bytes); at most {MAX_CONFIG_BYTES:,} bytes are accepted"
    )


def decode(raw: bytes) -> str:
    """UTF-8 text of ``raw`` (a byte-order mark is dropped), or ``TextProblem``."""
    if len(raw) > MAX_CONFIG_BYTES:
        raise too_big(len(raw))
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise TextProblem(
            f"the file is not UTF-8 text (byte 0x{raw[exc.start]:02x} on line {line}); "
            "save it as UTF-8 (in most editors: Save as… > Encoding: UTF-8)",
            line,
        ) from None


def check_size(text: str) -> None:
    if len(text) > MAX_CONFIG_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_CONFIG_BYTES:
        raise too_big(len(text.encode("utf-8", "surrogatepass")))


class BoundedLoader(yaml.SafeLoader):
    """A safe loader that counts what aliases repeat and refuses beyond the budget."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._repeated = 0
        self._sizes: dict[int, int] = {}
        self._open: list[str | None] = []

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            if event.anchor in self._open:
                raise TextProblem(
                    f"the alias *{event.anchor} is inside the value it repeats (&{event.anchor})",
                    event.start_mark.line + 1,
                )
            node = super().compose_node(parent, index)
            self._repeated += self._size(node)
            if self._repeated > MAX_ALIAS_VALUES:
                raise TextProblem(
                    f"aliases (*{event.anchor} and the others) repeat more than "
                    f"{MAX_ALIAS_VALUES:,} values; write the values out or use fewer aliases",
                    event.start_mark.line + 1,
                )
            return node
        anchor = getattr(self.peek_event(), "anchor", None)
        self._open.append(anchor)
        try:
            return super().compose_node(parent, index)
        finally:
            self._open.pop()

    def construct_scalar(self, node: Any) -> Any:
        value = super().construct_scalar(node)
        if isinstance(value, str) and _UNSTORABLE.search(value):
            raise TextProblem("a text may not contain a NUL character (\\0) or a lone surrogate "
                              "(\\ud800-\\udfff); write the character itself", node.start_mark.line + 1)
        return value

    def construct_yaml_int(self, node: Any) -> Any:
        try:
            value = super().construct_yaml_int(node)
        except ValueError:  # more digits than Python converts
            value = None
        if value is None or abs(value) > MAX_WHOLE:
            raise TextProblem(f"the number {str(node.value)[:30]} is too large: whole numbers may be "
                              f"at most {MAX_WHOLE:,} either way", node.start_mark.line + 1)
        return value

    def construct_yaml_float(self, node: Any) -> Any:
        value = super().construct_yaml_float(node)
        if not math.isfinite(value):
            raise TextProblem(f"the number {str(node.value)[:30]} is not finite: write an ordinary number",
                              node.start_mark.line + 1)
        return value

    def _size(self, node: yaml.Node) -> int:
        """Values in ``node`` with its aliases expanded (memoised: shared values count once to compute)."""
        known = self._sizes.get(id(node))
        if known is not None:
            return known
        total = 1
        if isinstance(node, yaml.SequenceNode):
            for item in node.value:
                total += self._size(item)
                if total > MAX_ALIAS_VALUES:
                    break
        elif isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                total += self._size(key) + self._size(value)
                if total > MAX_ALIAS_VALUES:
                    break
        self._sizes[id(node)] = total
        return total


BoundedLoader.add_constructor("tag:yaml.org,2002:int", BoundedLoader.construct_yaml_int)
BoundedLoader.add_constructor("tag:yaml.org,2002:float", BoundedLoader.construct_yaml_float)


def compose(text: str) -> tuple[yaml.Node | None, Any]:
    """The node tree (for line numbers) and the data, read once; raises ``yaml.YAMLError``,
    ``TextProblem``."""
    check_size(text)
    loader = BoundedLoader(text)
    try:
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except RecursionError:
        raise TextProblem("the YAML is nested too deeply") from None
    finally:
        loader.dispose()
    return node, data
