"""Reading YAML from outside with the same limits everywhere: size, nesting depth, no aliases.

The cabinet reads several YAML files it did not write (``tools.yaml``, cell files, robot
files). PyYAML's composer recurses once per nesting level, so a few kilobytes of ``[[[[...``
raised RecursionError deep inside the library (issue 25, item 8), and anchors with aliases can
make a tiny file expand into a huge document for whoever walks it. :func:`compose_yaml` first
scans the text's tokens (a linear, non-recursive pass) and refuses, with the line and column,
a file larger than ``max_bytes``, nested deeper than ``max_depth`` or holding an anchor or an
alias; only then does the composer run. Its errors are :class:`YamlLimitError`, a
``yaml.MarkedYAMLError``, so every reader's existing "not valid YAML at line N" handling
reports them too.
"""

from __future__ import annotations

from typing import Any

import yaml

#: Deepest nesting of mappings and sequences in a file from outside (the deepest file the
#: cabinet reads, a robot file, nests 4 deep).
MAX_YAML_DEPTH = 16
#: Largest file from outside by default [bytes].
MAX_YAML_BYTES = 256 * 1024

#: libyaml's safe loader where PyYAML was built with it: the same tokens and data four times
#: faster (a robot file: 10 ms instead of 40). Errors are always PyYAML's own (its messages show
#: the line with a caret; libyaml's do not): on any error the pure-Python loader runs again.
_FAST: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_OPEN = (yaml.FlowSequenceStartToken, yaml.FlowMappingStartToken, yaml.BlockSequenceStartToken,
         yaml.BlockMappingStartToken)
_CLOSE = (yaml.FlowSequenceEndToken, yaml.FlowMappingEndToken, yaml.BlockEndToken)


class YamlLimitError(yaml.MarkedYAMLError):
    """A file beyond one of the limits (its ``problem_mark`` says where)."""


def check_yaml(text: str, max_bytes: int = MAX_YAML_BYTES, max_depth: int = MAX_YAML_DEPTH) -> None:
    """Raise :class:`YamlLimitError` (or PyYAML's own scanner error) where ``text`` passes a
    limit; the work is linear in the length of ``text``."""
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > max_bytes:
        raise YamlLimitError(problem=f"the file has {size} bytes, more than the {max_bytes} allowed",
                             problem_mark=yaml.Mark("<file>", 0, 0, 0, None, None))
    try:
        _scan(text, max_depth, _FAST)
    except yaml.YAMLError:
        if _FAST is yaml.SafeLoader:
            raise
        _scan(text, max_depth, yaml.SafeLoader)   # PyYAML's own error, with its snippet and caret
        raise


def _scan(text: str, max_depth: int, loader: type) -> None:
    depth = 0
    for token in yaml.scan(text, Loader=loader):
        if isinstance(token, _OPEN):
            depth += 1
            if depth > max_depth:
                raise YamlLimitError(problem=f"nested deeper than {max_depth} levels: flatten it",
                                     problem_mark=token.start_mark)
        elif isinstance(token, _CLOSE):
            depth -= 1
        elif isinstance(token, (yaml.AnchorToken, yaml.AliasToken)):
            raise YamlLimitError(problem="anchors and aliases (&name, *name) are not allowed: write the "
                                         "values out", problem_mark=token.start_mark)


def compose_yaml(text: str, max_bytes: int = MAX_YAML_BYTES, max_depth: int = MAX_YAML_DEPTH) -> yaml.Node | None:
    """The node tree of ``text`` (None if empty) once :func:`check_yaml` passed."""
    check_yaml(text, max_bytes, max_depth)
    return yaml.compose(text, Loader=yaml.SafeLoader)


def load_yaml(text: str, max_bytes: int = MAX_YAML_BYTES, max_depth: int = MAX_YAML_DEPTH) -> Any:
    """The plain data of ``text`` (dicts, lists, scalars) once :func:`check_yaml` passed."""
    check_yaml(text, max_bytes, max_depth)
    try:
        return yaml.load(text, Loader=_FAST)
    except yaml.YAMLError:
        return yaml.safe_load(text)               # PyYAML's own verdict and message
