/* yaml_tree.c - YAML text -> owned node tree with lines (see yaml_tree.h). */
#include "scene/yaml_tree.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

/* Deeper nesting than a scene ever needs; the limit keeps hostile input off the C stack. */
#define MAX_DEPTH 64

typedef struct {
    yaml_parser_t parser;
    int origin;
    int errline;
    char *err;
    size_t errlen;
    char path[256];            /* dotted path of the mapping being built, for messages */
    int path_cut;              /* > 0 while path was too long to hold (no check then) */
    int in_sequence;           /* > 0 inside a sequence: keys there have no dotted path */
    size_t nodes;              /* nodes made so far (UMB_YTREE_MAX_NODES) */
    umb_ykey_check_fn check;
    void *check_ctx;
} builder;

static char *dup_text(const char *s, size_t len)
{
    char *d = malloc(len + 1);
    if (d) {
        memcpy(d, s, len);
        d[len] = '\0';
    }
    return d;
}

static int fail(builder *b, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(b->err, b->errlen, fmt, ap);
    va_end(ap);
    b->errline = line;
    return -1;
}

static int mark_line(yaml_mark_t m) { return (int)m.line + 1; }

/* libyaml's own words for what went wrong, with the line it points at. */
static int syntax_error(builder *b)
{
    const yaml_parser_t *p = &b->parser;
    if (p->error == YAML_MEMORY_ERROR)
        return fail(b, mark_line(p->mark), "out of memory while parsing YAML");
    /* Reader errors (bad encoding) carry only a byte offset; the reader's mark has the line. */
    int line = p->error == YAML_READER_ERROR ? mark_line(p->mark) : mark_line(p->problem_mark);
    const char *problem = p->problem ? p->problem : "unknown error";
    /* libyaml's context ("while parsing a flow sequence") says where the open construct began. */
    if (p->context)
        return fail(b, line, "YAML syntax error: %s (%s started at line %d)", problem, p->context,
                    mark_line(p->context_mark));
    return fail(b, line, "YAML syntax error: %s", problem);
}

static int next_event(builder *b, yaml_event_t *ev)
{
    if (!yaml_parser_parse(&b->parser, ev))
        return syntax_error(b);
    return 0;
}

static umb_ynode *new_node(umb_ynode_kind kind, int line, int origin)
{
    umb_ynode *n = calloc(1, sizeof *n);
    if (n) {
        n->kind = kind;
        n->line = line;
        n->origin = origin;
    }
    return n;
}

umb_ynode *umb_ynode_new_mapping(int line, int origin)
{
    return new_node(UMB_YNODE_MAPPING, line, origin);
}

umb_ynode *umb_ynode_new_scalar(const char *text, int plain, int line, int origin)
{
    umb_ynode *n = new_node(UMB_YNODE_SCALAR, line, origin);
    if (!n)
        return NULL;
    n->plain = plain;
    n->text = dup_text(text, strlen(text));
    if (!n->text) {
        free(n);
        return NULL;
    }
    return n;
}

void umb_ynode_free(umb_ynode *node)
{
    if (!node)
        return;
    for (size_t i = 0; i < node->n; i++) {
        if (node->kind == UMB_YNODE_MAPPING) {
            free(node->entries[i].key);
            umb_ynode_free(node->entries[i].value);
        } else if (node->kind == UMB_YNODE_SEQUENCE) {
            umb_ynode_free(node->items[i]);
        }
    }
    free(node->entries);
    free(node->index);
    free(node->items);
    free(node->text);
    free(node);
}

int umb_ynode_is_null(const umb_ynode *node)
{
    if (!node || node->kind != UMB_YNODE_SCALAR || !node->plain)
        return 0;
    const char *t = node->text;
    return !*t || !strcmp(t, "~") || !strcmp(t, "null") || !strcmp(t, "Null") ||
           !strcmp(t, "NULL");
}

/*
 * Key index: open addressing with linear probing, at most half full. The hash is FNV-1a keyed
 * with a per-process value (the address of a static, randomised by ASLR) and finished with
 * splitmix64's mixer, so a file cannot be written to make its keys collide.
 */
static uint64_t key_hash(const char *key)
{
    static const char anchor = 0;
    uint64_t h = 0xcbf29ce484222325ull ^ (uint64_t)(uintptr_t)&anchor;
    for (const unsigned char *p = (const unsigned char *)key; *p; p++)
        h = (h ^ *p) * 0x100000001b3ull;
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebull;
    return h ^ (h >> 31);
}

/* Slot of key in map's index: the one holding it, or the empty one where it would go. */
static size_t index_slot(const umb_ynode *map, const char *key)
{
    const size_t mask = map->index_cap - 1;
    for (size_t s = (size_t)key_hash(key) & mask;; s = (s + 1) & mask) {
        const size_t e = map->index[s];
        if (!e || !strcmp(map->entries[e - 1].key, key))
            return s;
    }
}

/* Makes the index hold entries 0..n-1 plus room for one more at most half full. */
static int index_reserve(umb_ynode *map, size_t n)
{
    if (2 * (n + 1) <= map->index_cap)
        return 0;
    size_t cap = map->index_cap ? 2 * map->index_cap : 16;
    while (2 * (n + 1) > cap)
        cap *= 2;
    size_t *idx = calloc(cap, sizeof *idx);
    if (!idx)
        return -1;
    free(map->index);
    map->index = idx;
    map->index_cap = cap;
    for (size_t i = 0; i < n; i++)
        map->index[index_slot(map, map->entries[i].key)] = i + 1;
    return 0;
}

umb_yentry *umb_ynode_find(const umb_ynode *map, const char *key)
{
    if (!map || map->kind != UMB_YNODE_MAPPING || !map->n || !map->index)
        return NULL;
    const size_t e = map->index[index_slot(map, key)];
    return e ? &map->entries[e - 1] : NULL;
}

/* Makes room for one more entry or item. */
static int grow(umb_ynode *n)
{
    if (n->n < n->cap)
        return 0;
    size_t cap = n->cap ? 2 * n->cap : 8;
    if (n->kind == UMB_YNODE_MAPPING) {
        umb_yentry *e = realloc(n->entries, cap * sizeof *e);
        if (!e)
            return -1;
        n->entries = e;
    } else {
        umb_ynode **it = realloc(n->items, cap * sizeof *it);
        if (!it)
            return -1;
        n->items = it;
    }
    n->cap = cap;
    return 0;
}

/* Appends without the duplicate check (the caller has done it). Takes ownership of key, value. */
static umb_yentry *append_entry(umb_ynode *map, char *key, umb_ynode *value, int line,
                                int origin)
{
    if (grow(map) || index_reserve(map, map->n)) {
        free(key);
        umb_ynode_free(value);
        return NULL;
    }
    umb_yentry *e = &map->entries[map->n++];
    e->key = key;
    e->line = line;
    e->origin = origin;
    e->value = value;
    map->index[index_slot(map, key)] = map->n;
    return e;
}

umb_yentry *umb_ynode_put(umb_ynode *map, const char *key, umb_ynode *value, int line,
                          int origin)
{
    umb_yentry *e = umb_ynode_find(map, key);
    if (e) {
        umb_ynode_free(e->value);
        e->value = value;
        e->line = line;
        e->origin = origin;
        return e;
    }
    char *k = dup_text(key, strlen(key));
    if (!k) {
        umb_ynode_free(value);
        return NULL;
    }
    return append_entry(map, k, value, line, origin);
}

static int build(builder *b, const yaml_event_t *ev, int depth, umb_ynode **out);

/* Counts one more node against UMB_YTREE_MAX_NODES. */
static int count_node(builder *b, int line)
{
    if (++b->nodes > UMB_YTREE_MAX_NODES)
        return fail(b, line, "more than %d YAML values (a scene has a few dozen)",
                    UMB_YTREE_MAX_NODES);
    return 0;
}

static int build_scalar(builder *b, const yaml_event_t *ev, umb_ynode **out)
{
    const char *v = (const char *)ev->data.scalar.value;
    size_t len = ev->data.scalar.length;
    int line = mark_line(ev->start_mark);
    /* A "\0" escape would silently cut the C string short, so refuse it. */
    if (memchr(v, '\0', len))
        return fail(b, line, "scalar contains a NUL character");
    if (count_node(b, line))
        return -1;
    umb_ynode *n = new_node(UMB_YNODE_SCALAR, line, b->origin);
    if (!n || !(n->text = dup_text(v, len))) {
        free(n);
        return fail(b, line, "out of memory");
    }
    n->plain = ev->data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
    *out = n;
    return 0;
}

static int build_sequence(builder *b, umb_ynode *seq, int depth)
{
    for (;;) {
        yaml_event_t ev;
        if (next_event(b, &ev))
            return -1;
        if (ev.type == YAML_SEQUENCE_END_EVENT) {
            yaml_event_delete(&ev);
            return 0;
        }
        umb_ynode *item = NULL;
        int rc = build(b, &ev, depth + 1, &item);
        yaml_event_delete(&ev);
        if (rc)
            return -1;
        if (grow(seq)) {
            umb_ynode_free(item);
            return fail(b, seq->line, "out of memory");
        }
        seq->items[seq->n++] = item;
    }
}

/* Reads one key event of a mapping into *key; refuses what a scene key can never be. */
static int read_key(builder *b, const yaml_event_t *ev, char **key)
{
    int line = mark_line(ev->start_mark);
    if (ev->type != YAML_SCALAR_EVENT)
        return fail(b, line, "mapping keys must be plain words, not %s",
                    ev->type == YAML_ALIAS_EVENT ? "aliases" : "mappings or sequences");
    if (ev->data.scalar.anchor)
        return fail(b, line, "anchors (&%s) are not supported", ev->data.scalar.anchor);
    const char *v = (const char *)ev->data.scalar.value;
    size_t len = ev->data.scalar.length;
    if (memchr(v, '\0', len))
        return fail(b, line, "key contains a NUL character");
    if (!(*key = dup_text(v, len)))
        return fail(b, line, "out of memory");
    return 0;
}

static int build_mapping(builder *b, umb_ynode *map, int depth)
{
    for (;;) {
        yaml_event_t ev;
        if (next_event(b, &ev))
            return -1;
        if (ev.type == YAML_MAPPING_END_EVENT) {
            yaml_event_delete(&ev);
            return 0;
        }
        char *key = NULL;
        int line = mark_line(ev.start_mark);
        int rc = read_key(b, &ev, &key);
        yaml_event_delete(&ev);
        if (rc)
            return -1;
        /* The caller's schema refuses an unknown key here, before its value is even read. */
        if (b->check && !b->in_sequence && !b->path_cut &&
            b->check(b->check_ctx, b->path, key, b->err, b->errlen)) {
            b->errline = line;
            free(key);
            return -1;
        }
        const umb_yentry *dup = umb_ynode_find(map, key);
        if (dup) {
            fail(b, line, "duplicate key '%s%s%s' (first given at line %d)", b->path,
                 *b->path ? "." : "", key, dup->line);
            free(key);
            return -1;
        }
        /* Extend the dotted path for messages about nested duplicates, then restore it. */
        const size_t plen = strlen(b->path);
        const int cut = (size_t)snprintf(b->path + plen, sizeof b->path - plen, "%s%s",
                                         plen ? "." : "", key) >= sizeof b->path - plen;
        b->path_cut += cut;
        umb_ynode *value = NULL;
        rc = next_event(b, &ev);
        if (!rc) {
            rc = build(b, &ev, depth + 1, &value);
            yaml_event_delete(&ev);
        }
        b->path[plen] = '\0';
        b->path_cut -= cut;
        if (rc) {
            free(key);
            return -1;
        }
        if (!append_entry(map, key, value, line, b->origin))
            return fail(b, line, "out of memory");
    }
}

static int build_collection(builder *b, umb_ynode_kind kind, int line, int depth,
                            umb_ynode **out)
{
    if (depth > MAX_DEPTH)
        return fail(b, line, "nesting deeper than %d levels", MAX_DEPTH);
    if (count_node(b, line))
        return -1;
    umb_ynode *n = new_node(kind, line, b->origin);
    if (!n)
        return fail(b, line, "out of memory");
    const int seq = kind == UMB_YNODE_SEQUENCE;
    b->in_sequence += seq;
    int rc = seq ? build_sequence(b, n, depth) : build_mapping(b, n, depth);
    b->in_sequence -= seq;
    if (rc) {
        umb_ynode_free(n);
        return -1;
    }
    *out = n;
    return 0;
}

/* Builds the node that starts with ev (the caller deletes ev). */
static int build(builder *b, const yaml_event_t *ev, int depth, umb_ynode **out)
{
    int line = mark_line(ev->start_mark);
    /* Anchors and aliases would make the tree a graph and `--set` ambiguous; scenes are small. */
    switch (ev->type) {
    case YAML_ALIAS_EVENT:
        return fail(b, line, "aliases (*%s) are not supported", ev->data.alias.anchor);
    case YAML_SCALAR_EVENT:
        if (ev->data.scalar.anchor)
            return fail(b, line, "anchors (&%s) are not supported", ev->data.scalar.anchor);
        return build_scalar(b, ev, out);
    case YAML_SEQUENCE_START_EVENT:
        if (ev->data.sequence_start.anchor)
            return fail(b, line, "anchors (&%s) are not supported",
                        ev->data.sequence_start.anchor);
        return build_collection(b, UMB_YNODE_SEQUENCE, line, depth, out);
    case YAML_MAPPING_START_EVENT:
        if (ev->data.mapping_start.anchor)
            return fail(b, line, "anchors (&%s) are not supported",
                        ev->data.mapping_start.anchor);
        return build_collection(b, UMB_YNODE_MAPPING, line, depth, out);
    default:
        return fail(b, line, "unexpected YAML event %d", (int)ev->type);
    }
}

/* Expects an event of the given type (the stream/document framing) and drops it. */
static int expect(builder *b, yaml_event_type_t type, yaml_event_t *ev)
{
    if (next_event(b, ev))
        return -1;
    if (ev->type != type) {
        int line = mark_line(ev->start_mark);
        yaml_event_delete(ev);
        return fail(b, line, "unexpected YAML event %d", (int)ev->type);
    }
    yaml_event_delete(ev);
    return 0;
}

/* Stream framing: nothing at all, or exactly one document. */
static int parse_stream(builder *b, umb_ynode **root)
{
    yaml_event_t ev;
    if (expect(b, YAML_STREAM_START_EVENT, &ev) || next_event(b, &ev))
        return -1;
    if (ev.type == YAML_STREAM_END_EVENT) {
        yaml_event_delete(&ev);
        return 0;
    }
    yaml_event_delete(&ev);            /* DOCUMENT_START: libyaml guarantees the order */
    if (next_event(b, &ev))
        return -1;
    int rc = build(b, &ev, 0, root);
    yaml_event_delete(&ev);
    if (rc || expect(b, YAML_DOCUMENT_END_EVENT, &ev) || next_event(b, &ev))
        return -1;
    int line = mark_line(ev.start_mark);
    int more = ev.type != YAML_STREAM_END_EVENT;
    yaml_event_delete(&ev);
    if (more)
        return fail(b, line, "a second YAML document starts here; a scene is one document");
    return 0;
}

int umb_ytree_parse(const char *text, size_t len, int origin, umb_ynode **root, int *errline,
                    char *err, size_t errlen)
{
    return umb_ytree_parse_checked(text, len, origin, NULL, NULL, root, errline, err, errlen);
}

int umb_ytree_parse_checked(const char *text, size_t len, int origin, umb_ykey_check_fn check,
                            void *check_ctx, umb_ynode **root, int *errline, char *err,
                            size_t errlen)
{
    builder b;
    memset(&b, 0, sizeof b);
    b.origin = origin;
    b.check = check;
    b.check_ctx = check_ctx;
    b.err = err;
    b.errlen = errlen;
    *root = NULL;
    *errline = 0;
    if (!yaml_parser_initialize(&b.parser)) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    yaml_parser_set_input_string(&b.parser, (const unsigned char *)text, len);
    int rc = parse_stream(&b, root);
    yaml_parser_delete(&b.parser);
    if (rc) {
        umb_ynode_free(*root);
        *root = NULL;
        *errline = b.errline;
    }
    return rc;
}
