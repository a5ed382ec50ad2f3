"""Translate pydantic ValidationErrors into InputErrors with dotted field paths.

``('holes', 0, 'charge', 'length')`` becomes ``holes[0].charge.length``; the tags that
pydantic puts into locations of tagged unions (monitor kinds) are dropped; an unknown key
lists the keys the table accepts and the nearest spelling.
"""

from __future__ import annotations

import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from rockblast.errors import InputError, InputErrors, did_you_mean

# Error type used for our own messages (design/quantities.py ``fail``); the translator
# shows ``msg`` verbatim.
RB_ERROR = "rockblast"

_MAX_REPR = 120
# What to give instead, for a required field that has an alternative ((holder, key) -> text).
_MISSING_HINT: dict[tuple, str] = {}


def _unwrap(t: Any) -> Any:
    """Strip Annotated and Optional; a real union is returned as a tuple of members."""
    while True:
        origin = typing.get_origin(t)
        if origin is typing.Annotated:
            t = typing.get_args(t)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(t) if a is not type(None)]
            if len(args) == 1:
                t = args[0]
            else:
                return tuple(_unwrap(a) for a in args)
        else:
            return t


def _is_model(t: Any) -> bool:
    return isinstance(t, type) and issubclass(t, BaseModel)


def _field(model: type[BaseModel], key: str):
    for name, info in model.model_fields.items():
        if key in (name, info.alias):
            return info
    return None


def walk(root: type[BaseModel], loc: tuple) -> tuple[str, type[BaseModel] | None]:
    """Dotted path for ``loc`` and the model class that holds its last element."""
    parts: list[str] = []
    t: Any = root
    holder = None
    for el in loc:
        t = _unwrap(t)
        if isinstance(t, tuple):  # tagged union: this element is the tag
            match = [m for m in t if _is_model(m) and _tag_matches(m, el)]
            if match:
                t = match[0]
                continue
            t = _unwrap(t[0])
        if isinstance(el, int):
            parts.append(f"[{el}]")
            args = typing.get_args(t)
            t = args[0] if args else None
        elif _is_model(t):
            holder = t
            parts.append(f".{el}")
            info = _field(t, el)
            t = info.annotation if info is not None else None
        else:
            parts.append(f".{el}")
            origin = typing.get_origin(t)
            t = typing.get_args(t)[1] if origin is dict else None
    return "".join(parts).lstrip("."), holder


def _tag_matches(model: type[BaseModel], tag: Any) -> bool:
    info = model.model_fields.get("kind")
    return info is not None and tag in typing.get_args(_unwrap(info.annotation))


def _keys(model: type[BaseModel]) -> list[str]:
    return [info.alias or name for name, info in model.model_fields.items()]


def _shown(value: Any) -> Any:
    """Long values (whole tables) are abbreviated so the message stays readable."""
    text = repr(value)
    return value if len(text) <= _MAX_REPR else text[: _MAX_REPR - 3] + "..."


def _reason(err: dict, holder: type[BaseModel] | None, key: Any) -> str:
    typ, ctx, msg = err["type"], err.get("ctx") or {}, err["msg"]
    if typ == RB_ERROR:
        return msg
    if typ == "missing":
        return "required field is missing" + _MISSING_HINT.get((holder, key), "")
    if typ == "extra_forbidden":
        allowed = _keys(holder) if holder is not None else []
        return f"unknown key '{key}'{did_you_mean(key, allowed, 1)} (allowed: {', '.join(allowed)})"
    if typ in ("float_type", "float_parsing"):
        return "expected a number"
    if typ in ("int_type", "int_parsing", "int_from_float"):
        return "expected a whole number"
    if typ in ("string_type", "string_sub_type"):
        return "expected a text string"
    if typ in ("bool_type", "bool_parsing"):
        return "expected true or false"
    if typ in ("list_type", "tuple_type"):
        return "expected a list (TOML array)"
    if typ in ("dict_type", "model_type", "model_attributes_type"):
        return "expected a table (key = value pairs)"
    if typ == "literal_error":
        # pydantic's "'a', 'b' or 'c'": split on both separators, then unquote each
        parts = str(ctx.get("expected", "")).split(" or ")
        allowed = [x.strip().strip("'\"") for part in parts for x in part.split(", ")]
        hint = (
            did_you_mean(err.get("input"), allowed, 1) if isinstance(err.get("input"), str) else ""
        )
        return f"must be one of {ctx.get('expected')}{hint}"
    if typ == "union_tag_invalid":
        return f"must be one of {ctx.get('expected_tags')}"
    if typ == "union_tag_not_found":
        return "required field is missing"
    if typ == "too_short":
        return f"needs at least {ctx.get('min_length')} item(s)"
    if typ in ("greater_than_equal", "greater_than", "less_than_equal", "less_than"):
        return msg.replace("Input should be", "must be")
    if typ.endswith("_type") or typ.endswith("_parsing"):
        return msg.replace("Input should be", "expected")
    return msg.removeprefix("Value error, ")


def _prefixed(prefix: str, field: str) -> str:
    if not prefix or not field:
        return prefix or field
    return prefix + field if field.startswith("[") else f"{prefix}.{field}"


def translate(exc: ValidationError, root: type[BaseModel], outermost: bool = True) -> InputErrors:
    """All errors of ``exc`` as one InputErrors (never a raw pydantic message).

    Paths are relative to ``root``; an error about ``root`` itself has an empty path,
    which only the ``outermost`` translation replaces by the model's name.
    """
    out: list[InputError] = []
    for err in exc.errors(include_url=False):
        loc = tuple(err["loc"])
        path, holder = walk(root, loc)
        inner = (err.get("ctx") or {}).get("error")
        if isinstance(inner, InputErrors | InputError):
            for e in inner.errors if isinstance(inner, InputErrors) else [inner]:
                out.append(InputError(_prefixed(path, e.field), e.value, e.reason))
            continue
        typ, ctx = err["type"], err.get("ctx") or {}
        value = _shown(err.get("input"))
        if typ == "missing":
            value = None
        elif typ.startswith("union_tag"):
            path, value = (
                _prefixed(path, str(ctx.get("discriminator", "")).strip("'")),
                ctx.get("tag"),
            )
        key = loc[-1] if loc else None
        out.append(InputError(path, value, _reason(err, holder, key)))
    if outermost:
        name = root.__name__.lower()
        out = [e if e.field else InputError(name, e.value, e.reason) for e in out]
    return InputErrors(out)
