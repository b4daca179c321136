
// The table: {{ nodes }} nodes of a bounding hierarchy over {{ objects }} objects, then one
// record per object. The renderer fills qr_table (group 0, binding 2) with
// QR_TABLE; the shader reads only qr_table, since a const array indexed at
// run time is copied into every invocation.
//
// Node i: rows 2i and 2i + 1, (min, miss) and (max, record): the box, the
// node after its subtree (where a ray that misses the box goes), and for a
// leaf the row of its first object's record (0 for an inner node, whose
// children follow it). Record: (group, object id, surface, the row of the
// leaf's next record or 0), the id negative for an object that casts no
// shadow, then the rows of its quadrics.
const QR_TABLE = array<vec4f, {{ rows | length }}>(
{% for row in rows %}
    {{ row.values }},{% if row.comment %} // {{ row.comment }}{% endif %}

{% endfor %}
);
