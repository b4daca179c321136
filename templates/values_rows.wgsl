
// The live values' rows (docs/semantics.md §10), one a value read from
// qr_values. The renderer fills qr_values (group 0, binding 3) with
// QR_VALUES; a render of another frame or an edit fills it with that
// frame's rows, formed in f64 in its own eye-centred frame, and keeps the
// pipeline.
const QR_VALUES = array<vec4f, {{ rows | length }}>(
{% for row in rows %}
    {{ row.values }}, // {{ row.comment }}
{% endfor %}
);
