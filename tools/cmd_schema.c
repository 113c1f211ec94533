/*
 * limber schema --xsd | --json [--plugin PATH.so ...]: the diagram format as an XML Schema
 * (XSD 1.0, for the XML spelling) or a JSON Schema (draft 2020-12, for the JSON spelling), so
 * editors can complete and check diagram files. The block types, their parameters (with their
 * documentation and defaults) and their ports come from the registered descriptors: the
 * built-in ones, plus those of the plugins given with --plugin. The rest, the fixed format, is
 * written here after engine/io/xml_read.c and json_read.c and docs/format.md; tests/cli_schema.sh
 * checks that schemas/ holds this output and validates every diagram of the tree against it.
 *
 * XSD 1.0 (all libxml2 and most XML editors know) cannot make an element's content depend on an
 * attribute's value, so the XSD enumerates the block types and, for <param> inside <block>, the
 * parameter names of all types together: a name no type has is refused, a name of another type
 * is not. The JSON Schema checks each block's parameters against its own type (if/then).
 */
#include <stddef.h>
#include <string.h>

#include "tools/cli.h"

/* The diagram schema version this limber reads (docs/format.md, section 14). */
#define SCHEMA_VERSION 1

/* ---- the fixed format ------------------------------------------------------------------- */

/* A <simulation> setting: words lists the allowed values of a setting that is a plain word
 * (NULL: an expression, as text or, in JSON, a number). */
typedef struct setting {
    const char *name;
    const char *const *words;
    const char *doc;
} setting;

static const char *const solvers[] = {"euler",  "heun",  "rk4",         "dopri5", "bdf",
                                      "bdf-dq", "adams", "adams-fixed", NULL};
static const char *const on_off[] = {"on", "off", NULL};
static const char *const loop_modes[] = {"solve", "error", NULL};

static const setting settings[] = {
    {"stop_time", NULL, "Stop time (s), after start_time. Default 10."},
    {"start_time", NULL, "Start time (s). Default 0."},
    {"solver", solvers,
     "euler, heun, rk4 (fixed step); dopri5 (default), bdf, bdf-dq, adams, adams-fixed "
     "(variable step)."},
    {"step", NULL,
     "The fixed step, positive (fixed-step solvers, default 1e-3); a first-step hint for "
     "variable-step solvers."},
    {"rtol", NULL, "Relative tolerance of the variable-step solvers. Default 1e-6."},
    {"atol", NULL, "Absolute tolerance of the variable-step solvers. Default 1e-9."},
    {"max_step", NULL,
     "Largest step of a variable-step solver, not negative; 0 or unset: (stop - start)/50."},
    {"output_step", NULL,
     "Spacing of the output rows, positive. Default: step, or (stop - start)/1000."},
    {"algebraic_loops", loop_modes,
     "solve (default): Newton at every evaluation; error: refuse a loop at compile time."},
    {"loop_rtol", NULL, "Relative tolerance of the algebraic-loop Newton solver. Default 1e-10."},
    {"loop_atol", NULL, "Absolute tolerance of the algebraic-loop Newton solver. Default 1e-12."},
    {"loop_max_iter", NULL, "Iteration limit per loop solve, 1 to 1e6. Default 50."},
    {"zero_crossings", on_off, "on (default) or off: locate zero crossings."},
    {"seed", NULL, "Seed of the noise sources, a whole number from 0 to 2^53. Default 1."},
    {"max_abs", NULL,
     "Growth watchdog: stop the run when a state or block output exceeds it in magnitude, "
     "positive. Default: none (docs/limits.md)."},
};
#define N_SETTINGS ((int)(sizeof settings / sizeof settings[0]))

/* Identifiers: block names, parameter names (docs/format.md, sections 3 and 5). */
#define IDENT "[A-Za-z_][A-Za-z0-9_]*"
/* A library named by <use>: letters, digits, '_', '.' and '-' (never a path); the JSON
 * spelling puts '-' last, where it needs no escape (a JSON string cannot hold "\-"). */
#define LIBRARY "[A-Za-z0-9_.\\-]+"
#define LIBRARY_JSON "[A-Za-z0-9_.-]+"

static const char *doc_or_empty(const char *s)
{
    return s ? s : "";
}

/* ---- XSD ---------------------------------------------------------------------------------- */

static void xml_text(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        if (*s == '&') {
            fputs("&amp;", f);
        } else if (*s == '<') {
            fputs("&lt;", f);
        } else if (*s == '>') {
            fputs("&gt;", f);
        } else {
            fputc(*s, f);
        }
    }
}

static void xsd_doc(FILE *f, int indent, const char *doc)
{
    fprintf(f, "%*s<xs:annotation><xs:documentation>", indent, "");
    xml_text(f, doc);
    fputs("</xs:documentation></xs:annotation>\n", f);
}

static void ports_line(FILE *f, void (*text)(FILE *, const char *), const char *what,
                       const lb_port_decl *p, int n, const char *letter)
{
    fprintf(f, "%s: ", what);
    if (n == LB_PORTS_VARIADIC) {
        fprintf(f, "%s1..%sn (their count set by the parameters)", letter, letter);
    } else if (n == 0) {
        fputs("none", f);
    }
    for (int i = 0; n != LB_PORTS_VARIADIC && i < n; i++) {
        fprintf(f, "%s%s (", i ? "; " : "", p[i].name);
        text(f, doc_or_empty(p[i].doc));
        fputc(')', f);
    }
    fputs(".", f);
}

static const char *default_text(const lb_param_decl *p)
{
    return !p->default_value ? "required" : p->default_value[0] ? p->default_value : "none";
}

/* A block type's whole description: its doc, ports and parameters. */
static void type_doc(FILE *f, void (*text)(FILE *, const char *), const lb_block_type *t)
{
    text(f, doc_or_empty(t->doc));
    text(f, "\n");
    ports_line(f, text, "Inputs", t->inputs, t->n_inputs, "u");
    text(f, "\n");
    ports_line(f, text, "Outputs", t->outputs, t->n_outputs, "y");
    text(f, "\nParameters: ");
    if (t->n_params == 0) {
        fputs("none.", f);
    }
    for (int i = 0; i < t->n_params; i++) {
        const lb_param_decl *p = &t->params[i];
        fprintf(f, "%s%s (%s, default ", i ? "; " : "", p->name,
                p->kind == LB_PARAM_STRING ? "string" : "real");
        text(f, default_text(p));
        fputs("): ", f);
        text(f, doc_or_empty(p->doc));
    }
}

static void xsd_block_types(FILE *f, lb_context *ctx)
{
    fputs("  <xs:simpleType name=\"blockType\">\n", f);
    xsd_doc(f, 4, "A block type (limber blocks lists them; docs/blocks.md describes them).");
    fputs("    <xs:restriction base=\"xs:string\">\n", f);
    for (int i = 0; lb_context_type_at(ctx, i); i++) {
        const lb_block_type *t = lb_context_type_at(ctx, i);
        fputs("      <xs:enumeration value=\"", f);
        xml_text(f, t->name);
        fputs("\">\n        <xs:annotation><xs:documentation>", f);
        type_doc(f, xml_text, t);
        fputs("</xs:documentation></xs:annotation>\n      </xs:enumeration>\n", f);
    }
    fputs("    </xs:restriction>\n  </xs:simpleType>\n", f);
}

/* Every parameter name of every type, in order of first appearance, documented with the types
 * that have it. */
static void xsd_param_names(FILE *f, lb_context *ctx)
{
    fputs("  <xs:simpleType name=\"blockParamName\">\n", f);
    xsd_doc(f, 4,
            "A parameter of the block's type. XSD 1.0 cannot tie the name to the type, so any "
            "type's parameter names are accepted here; limber check names the exact ones.");
    fputs("    <xs:restriction base=\"xs:string\">\n", f);
    for (int i = 0; lb_context_type_at(ctx, i); i++) {
        const lb_block_type *t = lb_context_type_at(ctx, i);
        for (int k = 0; k < t->n_params; k++) {
            const char *name = t->params[k].name;
            int seen = 0;
            for (int j = 0; j <= i && !seen; j++) {
                const lb_block_type *u = lb_context_type_at(ctx, j);
                for (int q = 0; q < (j == i ? k : u->n_params) && !seen; q++) {
                    seen = strcmp(u->params[q].name, name) == 0;
                }
            }
            if (seen) {
                continue;
            }
            fputs("      <xs:enumeration value=\"", f);
            xml_text(f, name);
            fputs("\">\n        <xs:annotation><xs:documentation>", f);
            for (int j = i, first = 1; lb_context_type_at(ctx, j); j++) {
                const lb_block_type *u = lb_context_type_at(ctx, j);
                for (int q = 0; q < u->n_params; q++) {
                    if (strcmp(u->params[q].name, name) == 0) {
                        fprintf(f, "%s%s: ", first ? "" : "\n", u->name);
                        xml_text(f, doc_or_empty(u->params[q].doc));
                        fputs(" (default ", f);
                        xml_text(f, default_text(&u->params[q]));
                        fputs(")", f);
                        first = 0;
                    }
                }
            }
            fputs("</xs:documentation></xs:annotation>\n      </xs:enumeration>\n", f);
        }
    }
    fputs("    </xs:restriction>\n  </xs:simpleType>\n", f);
}

static void xsd_simulation(FILE *f)
{
    fputs("  <xs:complexType name=\"simulation\">\n", f);
    xsd_doc(f, 4,
            "Run settings (docs/format.md, section 9): expressions in the top-level scope, or "
            "plain words. The command line overrides them.");
    for (int i = 0; i < N_SETTINGS; i++) {
        const setting *s = &settings[i];
        fprintf(f, "    <xs:attribute name=\"%s\"%s>\n", s->name,
                s->words ? "" : " type=\"nonEmpty\"");
        xsd_doc(f, 6, s->doc);
        if (s->words) {
            fputs("      <xs:simpleType><xs:restriction base=\"xs:string\">\n", f);
            for (const char *const *w = s->words; *w; w++) {
                fprintf(f, "        <xs:enumeration value=\"%s\"/>\n", *w);
            }
            fputs("      </xs:restriction></xs:simpleType>\n", f);
        }
        fputs("    </xs:attribute>\n", f);
    }
    fputs("  </xs:complexType>\n", f);
}

/* The children a scope may have: the diagram (root), or an inline subsystem. */
static void xsd_scope_children(FILE *f, int root)
{
    fputs("    <xs:choice minOccurs=\"0\" maxOccurs=\"unbounded\">\n"
          "      <xs:element name=\"parameters\" type=\"parameters\"/>\n"
          "      <xs:element name=\"inport\" type=\"port\"/>\n"
          "      <xs:element name=\"outport\" type=\"port\"/>\n"
          "      <xs:element name=\"block\" type=\"block\"/>\n"
          "      <xs:element name=\"subsystem\" type=\"subsystem\"/>\n"
          "      <xs:element name=\"connect\" type=\"connect\"/>\n",
          f);
    if (root) {
        fputs("      <xs:element name=\"simulation\" type=\"simulation\"/>\n"
              "      <xs:element name=\"log\" type=\"log\"/>\n"
              "      <xs:element name=\"use\" type=\"use\"/>\n",
              f);
    } else {
        fputs("      <xs:element name=\"param\" type=\"override\">\n", f);
        xsd_doc(f, 8,
                "An override of a parameter the subsystem defines, evaluated outside it. A "
                "subsystem with src may only have these.");
        fputs("      </xs:element>\n", f);
    }
    fputs("    </xs:choice>\n", f);
}

static void emit_xsd(FILE *f, lb_context *ctx)
{
    fprintf(f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<!-- The limber diagram format, XML spelling (schema %d), for editors and "
            "validators.\n"
            "     Generated by `limber schema` (its xsd option: XML comments cannot hold two "
            "hyphens)\n     from the block descriptors; do not edit.\n"
            "     docs/format.md describes the format; limber check applies every rule, this "
            "schema the\n"
            "     ones XSD 1.0 can say. -->\n"
            "<xs:schema xmlns:xs=\"http://www.w3.org/2001/XMLSchema\">\n",
            SCHEMA_VERSION);
    fputs("  <xs:element name=\"diagram\">\n", f);
    xsd_doc(f, 4,
            "A limber diagram: parameters, settings, blocks, subsystems, connections and logs, "
            "in any order.");
    fputs("    <xs:complexType>\n", f);
    xsd_scope_children(f, 1);
    fputs("      <xs:attribute name=\"schema\" use=\"required\">\n", f);
    xsd_doc(f, 8, "The format version: a positive integer this limber reads.");
    fprintf(f,
            "        <xs:simpleType><xs:restriction base=\"xs:positiveInteger\">\n"
            "          <xs:pattern value=\"[0-9]+\"/><xs:maxInclusive value=\"%d\"/>\n"
            "        </xs:restriction></xs:simpleType>\n"
            "      </xs:attribute>\n",
            SCHEMA_VERSION);
    fputs("      <xs:attribute name=\"name\" type=\"xs:string\">\n", f);
    xsd_doc(f, 8, "A name for people; not used by the engine.");
    fputs("      </xs:attribute>\n    </xs:complexType>\n  </xs:element>\n\n", f);

    fputs("  <xs:simpleType name=\"nonEmpty\">\n"
          "    <xs:restriction base=\"xs:string\"><xs:minLength value=\"1\"/></xs:restriction>\n"
          "  </xs:simpleType>\n"
          "  <xs:simpleType name=\"identifier\">\n"
          "    <xs:restriction base=\"xs:string\"><xs:pattern value=\"" IDENT
          "\"/></xs:restriction>\n"
          "  </xs:simpleType>\n\n",
          f);

    fputs("  <xs:complexType name=\"definition\">\n", f);
    xsd_doc(f, 4, "A parameter definition: a name and an expression.");
    fputs("    <xs:attribute name=\"name\" type=\"identifier\" use=\"required\"/>\n"
          "    <xs:attribute name=\"value\" type=\"xs:string\" use=\"required\"/>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"parameters\">\n",
          f);
    xsd_doc(f, 4, "Parameter definitions of this scope, evaluated in dependency order.");
    fputs("    <xs:sequence><xs:element name=\"param\" type=\"definition\" minOccurs=\"0\" "
          "maxOccurs=\"unbounded\"/></xs:sequence>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"override\">\n"
          "    <xs:attribute name=\"name\" type=\"identifier\" use=\"required\"/>\n"
          "    <xs:attribute name=\"value\" type=\"xs:string\" use=\"required\"/>\n"
          "  </xs:complexType>\n\n",
          f);

    fputs("  <xs:complexType name=\"blockParam\">\n", f);
    xsd_doc(f, 4,
            "A block parameter: an expression (real parameters) or literal text (string "
            "parameters).");
    fputs("    <xs:attribute name=\"name\" type=\"blockParamName\" use=\"required\"/>\n"
          "    <xs:attribute name=\"value\" type=\"xs:string\" use=\"required\"/>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"block\">\n",
          f);
    xsd_doc(f, 4, "A block: one instance of a block type.");
    fputs("    <xs:sequence><xs:element name=\"param\" type=\"blockParam\" minOccurs=\"0\" "
          "maxOccurs=\"unbounded\"/></xs:sequence>\n"
          "    <xs:attribute name=\"name\" type=\"identifier\" use=\"required\"/>\n"
          "    <xs:attribute name=\"type\" type=\"blockType\" use=\"required\"/>\n"
          "  </xs:complexType>\n\n",
          f);

    fputs("  <xs:complexType name=\"subsystem\">\n", f);
    xsd_doc(f, 4,
            "A subsystem: inline (its contents as children) or read from the file src, "
            "relative to this file.");
    xsd_scope_children(f, 0);
    fputs("    <xs:attribute name=\"name\" type=\"identifier\" use=\"required\"/>\n"
          "    <xs:attribute name=\"src\" type=\"nonEmpty\"/>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"port\">\n",
          f);
    xsd_doc(f, 4, "A port of the subsystem (or of this file, used through src=).");
    fputs("    <xs:attribute name=\"name\" type=\"nonEmpty\" use=\"required\"/>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"connect\">\n",
          f);
    xsd_doc(f, 4,
            "A connection: from one source (block.port, sub.port, or an inport of this "
            "subsystem) to one or more destinations, separated by blanks or commas.");
    fputs("    <xs:attribute name=\"from\" type=\"nonEmpty\" use=\"required\"/>\n"
          "    <xs:attribute name=\"to\" use=\"required\">\n"
          "      <xs:simpleType><xs:restriction base=\"xs:string\">"
          "<xs:pattern value=\".*[^\\s,].*\"/></xs:restriction></xs:simpleType>\n"
          "    </xs:attribute>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"log\">\n",
          f);
    xsd_doc(f, 4,
            "A logged signal, a path from the top of the diagram; name is its column (default: "
            "the signal); unit labels its plots (never converted).");
    fputs("    <xs:attribute name=\"signal\" type=\"nonEmpty\" use=\"required\"/>\n"
          "    <xs:attribute name=\"name\" type=\"nonEmpty\"/>\n"
          "    <xs:attribute name=\"unit\" type=\"nonEmpty\"/>\n"
          "  </xs:complexType>\n"
          "  <xs:complexType name=\"use\">\n",
          f);
    xsd_doc(f, 4, "A plugin library the diagram needs, found by name on LIMBER_PLUGIN_PATH.");
    fputs("    <xs:attribute name=\"library\" use=\"required\">\n"
          "      <xs:simpleType><xs:restriction base=\"xs:string\">"
          "<xs:pattern value=\"" LIBRARY "\"/></xs:restriction></xs:simpleType>\n"
          "    </xs:attribute>\n"
          "  </xs:complexType>\n\n",
          f);
    xsd_simulation(f);
    fputs("\n", f);
    xsd_block_types(f, ctx);
    fputs("\n", f);
    xsd_param_names(f, ctx);
    fputs("</xs:schema>\n", f);
}

/* ---- JSON Schema -------------------------------------------------------------------------- */

/* Text inside a JSON string literal (cli_json_string without the quotes). */
static void json_text(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fputc('\\', f);
            fputc(c, f);
        } else if (c == '\n') {
            fputs("\\n", f);
        } else if (c < 0x20) {
            fprintf(f, "\\u%04x", c);
        } else {
            fputc(c, f);
        }
    }
}

static void json_desc(FILE *f, const char *doc)
{
    fputs("\"description\": \"", f);
    json_text(f, doc);
    fputc('"', f);
}

static void json_block_type(FILE *f, const lb_block_type *t)
{
    int required = 0;
    fputs("    \"block.", f);
    json_text(f, t->name);
    fputs("\": {\n      ", f);
    fputs("\"description\": \"", f);
    type_doc(f, json_text, t);
    fputs("\",\n      \"type\": \"object\",\n      \"properties\": {\n", f);
    fputs("        \"type\": {\"const\": \"", f);
    json_text(f, t->name);
    fputs("\"},\n        \"params\": {\n          \"type\": \"object\",\n"
          "          \"properties\": {",
          f);
    for (int i = 0; i < t->n_params; i++) {
        const lb_param_decl *p = &t->params[i];
        fputs(i ? ",\n            \"" : "\n            \"", f);
        json_text(f, p->name);
        fputs("\": {", f);
        json_desc(f, doc_or_empty(p->doc));
        fputs(p->kind == LB_PARAM_STRING ? ", \"type\": \"string\""
                                         : ", \"$ref\": \"#/$defs/value\"",
              f);
        if (p->default_value && p->default_value[0]) {
            fputs(", \"default\": \"", f);
            json_text(f, p->default_value);
            fputc('"', f);
        }
        fputc('}', f);
        required += !p->default_value;
    }
    fputs(t->n_params ? "\n          },\n" : "},\n", f);
    if (required) {
        fputs("          \"required\": [", f);
        for (int i = 0, k = 0; i < t->n_params; i++) {
            if (!t->params[i].default_value) {
                fprintf(f, "%s\"", k++ ? ", " : "");
                json_text(f, t->params[i].name);
                fputc('"', f);
            }
        }
        fputs("],\n", f);
    }
    fputs("          \"additionalProperties\": false\n        }\n      },\n", f);
    fprintf(f, "      %s\"additionalProperties\": false\n    }",
            required ? "\"required\": [\"type\", \"params\"],\n      " : "");
}

static void json_settings(FILE *f)
{
    fputs("    \"simulation\": {\n      ", f);
    json_desc(f, "Run settings (docs/format.md, section 9): expressions in the top-level scope "
                 "(a number or a text), or plain words. The command line overrides them.");
    fputs(",\n      \"type\": \"object\",\n      \"properties\": {", f);
    for (int i = 0; i < N_SETTINGS; i++) {
        const setting *s = &settings[i];
        fprintf(f, "%s\n        \"%s\": {", i ? "," : "", s->name);
        json_desc(f, s->doc);
        if (s->words) {
            fputs(", \"enum\": [", f);
            for (const char *const *w = s->words; *w; w++) {
                fprintf(f, "%s\"%s\"", w == s->words ? "" : ", ", *w);
            }
            fputs("]}", f);
        } else {
            fputs(", \"$ref\": \"#/$defs/expression\"}", f);
        }
    }
    fputs("\n      },\n      \"additionalProperties\": false\n    },\n", f);
}

/* The definitions every scope shares, and the block dispatch on "type". */
static const char *const json_fixed_defs =
    "    \"scalar\": {\"type\": [\"number\", \"string\", \"boolean\"]},\n"
    "    \"value\": {\n"
    "      \"description\": \"A number, an expression, true/false (1/0), a row vector (an array "
    "of those) or a matrix (an array of rows).\",\n"
    "      \"anyOf\": [\n"
    "        {\"$ref\": \"#/$defs/scalar\"},\n"
    "        {\"type\": \"array\", \"items\": {\"$ref\": \"#/$defs/scalar\"}},\n"
    "        {\"type\": \"array\", \"items\": {\"type\": \"array\", \"items\": {\"$ref\": "
    "\"#/$defs/scalar\"}}}\n"
    "      ]\n"
    "    },\n"
    "    \"expression\": {\"anyOf\": [{\"type\": \"number\"}, {\"type\": \"string\", "
    "\"minLength\": 1}]},\n"
    "    \"definitions\": {\n"
    "      \"description\": \"Parameter definitions of this scope: name -> value, evaluated in "
    "dependency order.\",\n"
    "      \"type\": \"object\",\n"
    "      \"propertyNames\": {\"pattern\": \"^" IDENT "$\"},\n"
    "      \"additionalProperties\": {\"$ref\": \"#/$defs/value\"}\n"
    "    },\n"
    "    \"ports\": {\"type\": \"array\", \"items\": {\"type\": \"string\", \"minLength\": 1}, "
    "\"uniqueItems\": true},\n"
    "    \"endpoint\": {\"type\": \"string\", \"pattern\": \"^[^\\\\s,]+$\"},\n"
    "    \"connections\": {\n"
    "      \"type\": \"array\",\n"
    "      \"items\": {\n"
    "        \"description\": \"A connection: from one source to one or more destinations "
    "(fan-out).\",\n"
    "        \"type\": \"object\",\n"
    "        \"properties\": {\n"
    "          \"from\": {\"type\": \"string\", \"minLength\": 1},\n"
    "          \"to\": {\"anyOf\": [{\"$ref\": \"#/$defs/endpoint\"}, {\"type\": \"array\", "
    "\"items\": {\"$ref\": \"#/$defs/endpoint\"}, \"minItems\": 1}]}\n"
    "        },\n"
    "        \"required\": [\"from\", \"to\"],\n"
    "        \"additionalProperties\": false\n"
    "      }\n"
    "    },\n"
    "    \"blocks\": {\n"
    "      \"description\": \"The blocks and subsystems of this scope, by name.\",\n"
    "      \"type\": \"object\",\n"
    "      \"propertyNames\": {\"pattern\": \"^" IDENT "$\"},\n"
    "      \"additionalProperties\": {\"$ref\": \"#/$defs/block\"}\n"
    "    },\n"
    "    \"overrides\": {\n"
    "      \"type\": \"object\",\n"
    "      \"propertyNames\": {\"pattern\": \"^" IDENT "$\"},\n"
    "      \"additionalProperties\": {\"$ref\": \"#/$defs/value\"}\n"
    "    },\n"
    "    \"subsystem\": {\n"
    "      \"description\": \"A subsystem: inline, or read from the file src (relative to this "
    "file), which then only takes params overrides.\",\n"
    "      \"type\": \"object\",\n"
    "      \"if\": {\"required\": [\"src\"]},\n"
    "      \"then\": {\n"
    "        \"properties\": {\n"
    "          \"type\": {\"const\": \"subsystem\"},\n"
    "          \"src\": {\"type\": \"string\", \"minLength\": 1},\n"
    "          \"params\": {\"$ref\": \"#/$defs/overrides\"}\n"
    "        },\n"
    "        \"additionalProperties\": false\n"
    "      },\n"
    "      \"else\": {\n"
    "        \"properties\": {\n"
    "          \"type\": {\"const\": \"subsystem\"},\n"
    "          \"params\": {\"$ref\": \"#/$defs/overrides\"},\n"
    "          \"parameters\": {\"$ref\": \"#/$defs/definitions\"},\n"
    "          \"inports\": {\"$ref\": \"#/$defs/ports\"},\n"
    "          \"outports\": {\"$ref\": \"#/$defs/ports\"},\n"
    "          \"blocks\": {\"$ref\": \"#/$defs/blocks\"},\n"
    "          \"connections\": {\"$ref\": \"#/$defs/connections\"}\n"
    "        },\n"
    "        \"additionalProperties\": false\n"
    "      }\n"
    "    },\n";

static void emit_json(FILE *f, lb_context *ctx)
{
    fputs("{\n  \"$schema\": \"https://json-schema.org/draft/2020-12/schema\",\n"
          "  \"title\": \"limber diagram\",\n  ",
          f);
    fprintf(f,
            "\"$comment\": \"The limber diagram format, JSON spelling (schema %d). Generated by "
            "`limber schema --json` from the block descriptors; do not edit. "
            "docs/format.md describes the format; limber check applies every rule.\",\n",
            SCHEMA_VERSION);
    fputs("  \"type\": \"object\",\n  \"properties\": {\n"
          "    \"$schema\": {\"description\": \"This schema, for editors; limber ignores it.\", "
          "\"type\": \"string\"},\n",
          f);
    fprintf(f,
            "    \"schema\": {\"description\": \"The format version.\", \"type\": \"integer\", "
            "\"minimum\": 1, \"maximum\": %d},\n",
            SCHEMA_VERSION);
    fputs("    \"name\": {\"description\": \"A name for people; not used by the engine.\", "
          "\"type\": \"string\"},\n"
          "    \"parameters\": {\"$ref\": \"#/$defs/definitions\"},\n"
          "    \"simulation\": {\"$ref\": \"#/$defs/simulation\"},\n"
          "    \"inports\": {\"$ref\": \"#/$defs/ports\"},\n"
          "    \"outports\": {\"$ref\": \"#/$defs/ports\"},\n"
          "    \"blocks\": {\"$ref\": \"#/$defs/blocks\"},\n"
          "    \"connections\": {\"$ref\": \"#/$defs/connections\"},\n"
          "    \"log\": {\n"
          "      \"description\": \"Logged signals: paths from the top of the diagram, and their "
          "column names.\",\n"
          "      \"type\": \"array\",\n"
          "      \"items\": {\n"
          "        \"type\": \"object\",\n"
          "        \"properties\": {\"signal\": {\"type\": \"string\", \"minLength\": 1}, "
          "\"name\": {\"type\": \"string\", \"minLength\": 1}, "
          "\"unit\": {\"type\": \"string\", \"minLength\": 1}},\n"
          "        \"required\": [\"signal\"],\n"
          "        \"additionalProperties\": false\n"
          "      }\n"
          "    },\n"
          "    \"use\": {\n"
          "      \"description\": \"Plugin libraries the diagram needs, found by name on "
          "LIMBER_PLUGIN_PATH.\",\n"
          "      \"type\": \"array\",\n"
          "      \"items\": {\"type\": \"string\", \"pattern\": \"^" LIBRARY_JSON "$\"}\n"
          "    }\n"
          "  },\n"
          "  \"required\": [\"schema\"],\n"
          "  \"additionalProperties\": false,\n"
          "  \"$defs\": {\n",
          f);
    fputs(json_fixed_defs, f);
    json_settings(f);
    /* A block: "type" picks the definition its keys are checked against. */
    fputs("    \"block\": {\n      \"type\": \"object\",\n      \"properties\": {\"type\": "
          "{\"enum\": [\"subsystem\"",
          f);
    for (int i = 0; lb_context_type_at(ctx, i); i++) {
        fputs(", \"", f);
        json_text(f, lb_context_type_at(ctx, i)->name);
        fputc('"', f);
    }
    fputs("]}},\n      \"required\": [\"type\"],\n      \"allOf\": [\n"
          "        {\"if\": {\"properties\": {\"type\": {\"const\": \"subsystem\"}}}, \"then\": "
          "{\"$ref\": \"#/$defs/subsystem\"}}",
          f);
    for (int i = 0; lb_context_type_at(ctx, i); i++) {
        const char *name = lb_context_type_at(ctx, i)->name;
        fputs(",\n        {\"if\": {\"properties\": {\"type\": {\"const\": \"", f);
        json_text(f, name);
        fputs("\"}}}, \"then\": {\"$ref\": \"#/$defs/block.", f);
        json_text(f, name);
        fputs("\"}}", f);
    }
    fputs("\n      ]\n    }", f);
    for (int i = 0; lb_context_type_at(ctx, i); i++) {
        fputs(",\n", f);
        json_block_type(f, lb_context_type_at(ctx, i));
    }
    fputs("\n  }\n}\n", f);
}

/* ---- the command -------------------------------------------------------------------------- */

typedef struct schema_args {
    int xsd, json;
} schema_args;

static const cli_opt schema_opts[] = {
    {.name = "xsd",
     .kind = CLI_FLAG,
     .offset = offsetof(schema_args, xsd),
     .help = "an XML Schema (XSD 1.0) for diagrams in XML"},
    {.name = "json",
     .kind = CLI_FLAG,
     .offset = offsetof(schema_args, json),
     .help = "a JSON Schema (draft 2020-12) for diagrams in JSON"},
    {.kind = CLI_INCLUDE, .include = cli_opts_plugin},
    {0}};

const cli_command cli_cmd_schema = {
    .name = "schema",
    .synopsis = "--xsd|--json [--plugin PATH.so ...]",
    .summary = "the diagram format as an XML Schema or a JSON Schema, for editors",
    .opts = schema_opts,
    .epilog = "The schemas of the built-in blocks are installed in share/limber/schemas/;\n"
              "--plugin adds a plugin's block types.\n",
    .min_pos = 0,
    .max_pos = 0};

int cmd_schema(int argc, char **argv)
{
    schema_args a = {0};
    cli_common c;
    lb_context *ctx;
    int rc;
    cli_common_init(&c);
    rc = cli_opts_parse(&cli_cmd_schema, argc, argv, &a, &c);
    if (rc == CLI_OK && a.xsd + a.json != 1) {
        fprintf(stderr, "limber schema: give one of --xsd and --json\n");
        rc = CLI_BAD_INPUT;
    }
    ctx = rc == CLI_OK ? cli_context_with(&c.plugins) : NULL;
    if (rc == CLI_OK && !ctx) {
        rc = CLI_BAD_INPUT;
    }
    if (rc == CLI_OK) {
        if (a.xsd) {
            emit_xsd(stdout, ctx);
        } else {
            emit_json(stdout, ctx);
        }
        if (fflush(stdout) != 0 || ferror(stdout)) {
            perror("limber schema: standard output");
            rc = CLI_SIM_FAILED;
        }
    }
    lb_context_destroy(ctx);
    cli_common_free(&c);
    return rc == CLI_HELP_SHOWN ? CLI_OK : rc;
}
