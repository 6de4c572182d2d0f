"""Input forms generated from the config schemas (schema.py), bound to a raw config dict.

The form edits the TOML structure (``raw``) that ``vedapy.run`` takes: a field left
empty is left out of the config (its default applies, shown as the placeholder); every
change calls ``on_change``. Field errors are shown where ``mark_errors`` puts them.
"""
from __future__ import annotations

import panel as pn

from ..interactions import ADDITIVE_FORCES, MODELS
from .schema import FieldSpec, model_specs, section_specs, tool_tabs
from .values import convert_numbers, get_path, join_quantity, literal_text, parse_literal, set_path, split_quantity

__all__ = ["ConfigForm"]

# a field whose value vedapy refuses: a red frame (Bokeh widgets live in a shadow DOM, so
# the rule is given to each widget)
INVALID_CSS = ":host(.vedapy-invalid) input { border: 2px solid #b00020; background: #fff4f4; }"


def _help(spec: FieldSpec) -> str:
    parts = [spec.help[:1].upper() + spec.help[1:] if spec.help else ""]
    if spec.allowed:
        parts.append(f"Allowed: {spec.allowed}" + (f" (in {spec.unit})" if spec.unit else "") + ".")
    parts.append(f"Default: {spec.default_text}. Key: {spec.dotted}")
    return " ".join(p for p in parts if p)


class _Field:
    """The widgets of one key, its error line and how it writes into the raw config."""

    def __init__(self, form: "ConfigForm", spec: FieldSpec):
        self.form, self.spec = form, spec
        value = get_path(form.raw, spec.path)
        name = spec.label + (f" [{spec.unit}]" if spec.kind == "quantity" and len(spec.units) <= 1 and spec.unit else "")
        css = ["vedapy-field", "vedapy-field-" + spec.dotted.replace(".", "-").replace("_", "-")]
        self.unit = None
        if spec.kind == "choice":
            options = {literal_text(c): c for c in spec.choices}
            self.input = pn.widgets.Select(label=name, options=list(options), description=_help(spec),
                                           value=literal_text(value if value is not None else spec.default)
                                           if literal_text(value if value is not None else spec.default) in options
                                           else list(options)[0], css_classes=css, width=215)
            self._options = options
        elif spec.kind == "bool":
            self.input = pn.widgets.Checkbox(label=name, value=bool(value if value is not None else spec.default),
                                             css_classes=css)
        elif spec.kind == "quantity":
            text, unit = ("", spec.unit) if value is None else split_quantity(value, spec.unit, spec.units)
            self.input = pn.widgets.TextInput(label=name, value=text, placeholder=spec.default_text.strip('"'),
                                              description=_help(spec), css_classes=css, width=215,
                                              stylesheets=[INVALID_CSS])
            if len(spec.units) > 1:
                self.unit = pn.widgets.Select(label="unit", options=list(spec.units),
                                              value=unit if unit in spec.units else spec.unit, width=78,
                                              css_classes=["vedapy-unit"])
                self.unit.param.watch(self._unit_changed, "value")
        else:
            self.input = pn.widgets.TextInput(label=name, value=literal_text(value), description=_help(spec),
                                              placeholder=spec.default_text.strip('"'), css_classes=css, width=215,
                                              stylesheets=[INVALID_CSS])
        self.input.param.watch(self._changed, "value")
        self.error = pn.pane.Markdown("", visible=False, css_classes=["vedapy-field-error"],
                                      styles={"color": "#b00020", "font-size": "0.85em"}, margin=(0, 10))
        row = [self.input] + ([self.unit] if self.unit is not None else [])
        self.view = pn.Column(pn.Row(*row, margin=0), self.error, margin=(0, 0, 4, 0))

    def _unit_changed(self, event):
        self.input.value = convert_numbers(self.input.value, event.old, event.new)

    def value(self):
        spec = self.spec
        if spec.kind == "choice":
            v = self._options[self.input.value]
            return None if v == spec.default else v
        if spec.kind == "bool":
            return None if self.input.value == bool(spec.default) else bool(self.input.value)
        if spec.kind == "quantity":
            return join_quantity(self.input.value, self.unit.value if self.unit is not None else spec.unit)
        return parse_literal(self.input.value)

    def _changed(self, event=None):
        if self.form.updating:
            return
        set_path(self.form.raw, self.spec.path, self.value())
        self.form.changed()

    def show_error(self, text: str) -> None:
        self.error.object = text
        self.error.visible = bool(text)
        self.input.css_classes = [c for c in self.input.css_classes if c != "vedapy-invalid"] + (
            ["vedapy-invalid"] if text else [])


class ConfigForm:
    """The tabs of one tool's inputs over the raw config `raw` (edited in place)."""

    def __init__(self, raw: dict, on_change):
        self.raw, self.on_change, self.updating = raw, on_change, False
        self.fields: dict[str, _Field] = {}
        self.builds = 0
        self.tabs = pn.Tabs(dynamic=True, sizing_mode="stretch_width", css_classes=["vedapy-form"])
        self.build()

    # -- building --------------------------------------------------------------------------
    def build(self) -> None:
        """(Re)build every widget from `raw` (a tool, example, model or TOML change)."""
        self.fields = {}
        active = self.tabs.active
        items = []
        for title, sections in tool_tabs(self.raw["tool"]):
            from ..tools import TOOLS
            tool = TOOLS.get(self.raw["tool"])
            body = []
            for s in sections:
                if s == "sample":
                    body.append(self._sample("sample"))
                else:
                    body.append(self._card(s, section_specs(tool.sections[s], (s,)),
                                           (tool.sections[s].__doc__ or "").strip().splitlines()[0]))
            items.append((title, pn.Column(*body, sizing_mode="stretch_width")))
        self.tabs[:] = items
        self.tabs.active = min(active, len(items) - 1)
        # which build the page shows (a class, so that a test can wait for a rebuilt form)
        self.builds += 1
        self.tabs.css_classes = ["vedapy-form", f"vedapy-build-{self.builds}"]

    def _widgets(self, specs) -> list:
        out = []
        for spec in specs:
            if spec.kind == "table":
                out.append(self._card(spec.label, spec.children, spec.help, collapsed=False))
            elif spec.kind == "variant":
                out.append(self._variant(spec))
            else:
                f = _Field(self, spec)
                self.fields[spec.dotted] = f
                out.append(f.view)
        return out

    def _card(self, title, specs, doc="", collapsed=False):
        """A table's card: its plain keys side by side, then its sub-tables below them."""
        plain = [s for s in specs if s.kind not in ("table", "variant")]
        tables = [s for s in specs if s.kind in ("table", "variant")]
        head = pn.pane.Markdown(doc, styles={"color": "#555", "font-size": "0.9em"}, margin=(0, 10)) if doc else None
        return pn.Card(*([head] if head else []), pn.GridBox(*self._widgets(plain), ncols=3, sizing_mode="stretch_width"),
                       *self._widgets(tables), title=title, collapsed=collapsed,
                       sizing_mode="stretch_width", margin=(4, 0))

    def _plain_then_tables(self, specs) -> list:
        plain = [s for s in specs if s.kind not in ("table", "variant")]
        tables = [s for s in specs if s.kind in ("table", "variant")]
        return [pn.GridBox(*self._widgets(plain), ncols=3, sizing_mode="stretch_width"), *self._widgets(tables)]

    def _variant(self, spec: FieldSpec):
        """A table that is one of several kinds (viscoelastic = { model = ... }): its kind,
        then that kind's own fields."""
        current = get_path(self.raw, spec.path)
        tag = current.get(spec.tag_key) if isinstance(current, dict) else None
        options = ["none"] + list(spec.variants)
        choose = pn.widgets.Select(label=f"{spec.label}: {spec.tag_key}", options=options,
                                   value=tag if tag in spec.variants else "none", description=spec.help,
                                   css_classes=["vedapy-field", "vedapy-field-" + spec.dotted.replace(".", "-")],
                                   width=215)

        def chosen(event):
            if self.updating:
                return
            set_path(self.raw, spec.path, None if event.new == "none" else {spec.tag_key: event.new})
            self.rebuild()
        choose.param.watch(chosen, "value")
        body = self._plain_then_tables(spec.variants[tag]) if tag in spec.variants else []
        return pn.Card(choose, *body, title=spec.label,
                       sizing_mode="stretch_width", margin=(4, 0))

    def _sample(self, prefix: str):
        """The tip-sample interaction: the model, its own parameters (those of the model
        chosen), the additive forces switched on, each with its parameters."""
        table = get_path(self.raw, (prefix,)) or {}
        model = table.get("model") if isinstance(table, dict) else None
        model_select = pn.widgets.Select(label="model", options=MODELS.names(),
                                         value=model if model in MODELS else "dmt", width=260,
                                         css_classes=["vedapy-field", "vedapy-field-sample-model"],
                                         description="tip-sample model (`vedapy models` lists them)")
        if model not in MODELS:
            set_path(self.raw, (prefix, "model"), model_select.value)
            model = model_select.value

        def model_chosen(event):
            if self.updating:
                return
            keep = {k: v for k, v in (get_path(self.raw, (prefix,)) or {}).items() if k in ADDITIVE_FORCES}
            self.raw[prefix] = {"model": event.new, **keep}      # another model: its own parameters
            self.rebuild()
        model_select.param.watch(model_chosen, "value")
        summary = MODELS.get(model).summary
        parts = [pn.Row(model_select, pn.pane.Markdown(f"{summary} ({MODELS.get(model).reference})",
                                                       styles={"color": "#555"}), sizing_mode="stretch_width"),
                 *self._plain_then_tables(model_specs(MODELS, model, (prefix,)))]
        for name in ADDITIVE_FORCES.names():
            on = isinstance(table, dict) and isinstance(table.get(name), dict)
            box = pn.widgets.Checkbox(label=f"add {name}: {ADDITIVE_FORCES.get(name).summary}", value=on,
                                      css_classes=["vedapy-additive-" + name])

            def toggled(event, name=name):
                if self.updating:
                    return
                set_path(self.raw, (prefix, name), {} if event.new else None)
                self.rebuild()
            box.param.watch(toggled, "value")
            parts.append(box)
            if on:
                parts.append(pn.Column(*self._plain_then_tables(model_specs(ADDITIVE_FORCES, name, (prefix, name))),
                                       sizing_mode="stretch_width", margin=(0, 0, 0, 30)))
        return pn.Card(*parts, title="sample (tip-sample interaction)", sizing_mode="stretch_width")

    def rebuild(self) -> None:
        self.build()
        self.changed()

    def changed(self) -> None:
        self.on_change()

    # -- errors ----------------------------------------------------------------------------
    def mark_errors(self, errors: dict) -> list[str]:
        """Show each message of `errors` (dotted key -> text) at its field; returns the
        messages no field shows (keys the form has no field for)."""
        for f in self.fields.values():
            f.show_error("")
        rest = []
        for key, text in errors.items():
            f = self._field_for(key)
            if f is None:
                rest.append(text)
            else:
                f.show_error(text if not f.error.object else f.error.object + "\n\n" + text)
        return rest

    def _field_for(self, key: str):
        parts = key.split(".")
        while parts:
            f = self.fields.get(".".join(parts))
            if f is not None:
                return f
            parts.pop()
        return None

    def tab_of_field(self, key: str) -> int | None:
        f = self._field_for(key)
        if f is None:
            return None
        for i, tab in enumerate(self.tabs.objects):
            if any(obj is f.input for obj in tab.select(pn.widgets.Widget)):
                return i
        return None
