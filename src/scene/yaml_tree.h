/*
 * yaml_tree.h - a small owned tree of YAML nodes (mapping / sequence / scalar), built with
 * libyaml's event parser, that remembers where each node came from.
 *
 * libyaml's own document API keeps marks but offers no way to graft or replace nodes, which
 * `--set key=value` needs; this tree does both and stays trivially freeable. Private to scene/.
 */
#ifndef UMBRA_YAML_TREE_H
#define UMBRA_YAML_TREE_H

#include <stddef.h>

typedef enum { UMB_YNODE_SCALAR, UMB_YNODE_MAPPING, UMB_YNODE_SEQUENCE } umb_ynode_kind;

typedef struct umb_ynode umb_ynode;

/* One key: value pair of a mapping. The key is always a scalar, kept as text. */
typedef struct {
    char *key;
    int line;                  /* 1-based line of the key */
    int origin;                /* caller's tag for the text the key came from */
    umb_ynode *value;          /* owned, never NULL */
} umb_yentry;

struct umb_ynode {
    umb_ynode_kind kind;
    int line;                  /* 1-based line where the node starts */
    int origin;                /* caller's tag (scene.c: -1 the file, i the i-th --set) */
    char *text;                /* SCALAR: value, NUL-terminated */
    int plain;                 /* SCALAR: 1 when unquoted (only plain scalars can be numbers) */
    size_t n, cap;             /* MAPPING: entries, SEQUENCE: items */
    umb_yentry *entries;       /* MAPPING */
    umb_ynode **items;         /* SEQUENCE */
    size_t *index;             /* MAPPING: hash slots holding entry number + 1 (0: empty) */
    size_t index_cap;          /* slots, a power of two (0: no index yet) */
};

/* Refuses a key as soon as it is read. path is the dotted path of the mapping that holds it
 * ("" for the document's root mapping); called only for mappings reached from a root mapping
 * through mappings alone (never inside a sequence). Returns 0 to accept, or non-zero with the
 * message in err. */
typedef int (*umb_ykey_check_fn)(void *ctx, const char *path, const char *key, char *err,
                                 size_t errlen);

/* A document may hold at most this many nodes: a scene has a few dozen, and the cap bounds the
 * tree's memory whatever the text (a 16 MiB flow list would otherwise be ~8M nodes). */
#define UMB_YTREE_MAX_NODES 100000

/* Parses text[0..len) (at most one document) into *root; an empty stream gives *root = NULL.
 * Every node is stamped with origin. Duplicate keys (found in constant time per key), anchors,
 * aliases, non-scalar keys and more than UMB_YTREE_MAX_NODES nodes are refused. On failure
 * returns non-zero, *root = NULL, *errline = the 1-based line and err holds the message without
 * any location prefix; it quotes the text as it is (the caller escapes it for printing). */
int umb_ytree_parse(const char *text, size_t len, int origin, umb_ynode **root, int *errline,
                    char *err, size_t errlen);

/* The same, with check (may be NULL) consulted for every key as it is read. */
int umb_ytree_parse_checked(const char *text, size_t len, int origin, umb_ykey_check_fn check,
                            void *check_ctx, umb_ynode **root, int *errline, char *err,
                            size_t errlen);

void umb_ynode_free(umb_ynode *node);

/* New empty mapping, or a plain scalar holding text; NULL when out of memory. */
umb_ynode *umb_ynode_new_mapping(int line, int origin);
umb_ynode *umb_ynode_new_scalar(const char *text, int plain, int line, int origin);

/* Entry of map with that key, or NULL; constant time on average. */
umb_yentry *umb_ynode_find(const umb_ynode *map, const char *key);

/* Sets map[key] = value, replacing (and freeing) an existing value, else appending. Takes
 * ownership of value, also on failure. Returns the entry, or NULL when out of memory. */
umb_yentry *umb_ynode_put(umb_ynode *map, const char *key, umb_ynode *value, int line,
                          int origin);

/* A plain empty / ~ / null scalar: YAML's null, e.g. `key:` with nothing after it. */
int umb_ynode_is_null(const umb_ynode *node);

#endif
