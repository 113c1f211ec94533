/*
 * The name index (engine/core/names.c) and "did you mean" (engine/core/suggest.c).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/core/names.h"
#include "engine/core/suggest.h"
#include "testlib.h"

static void test_index(void)
{
    enum { N = 5000 };
    static char keys[N][16];
    lb_names t;
    lb__names_init(&t, NULL);
    CHECK(lb__names_find(&t, "a") == -1); /* empty table: no allocation needed to miss */
    for (int i = 0; i < N; i++) {
        snprintf(keys[i], sizeof keys[i], "blk%d", i);
        CHECK(lb__names_add(&t, keys[i], strlen(keys[i]), i) == -1);
    }
    CHECK(t.n == N);
    CHECK(2 * t.n <= t.cap); /* at most half full after growing */
    for (int i = 0; i < N; i += 7) {
        char probe[16];
        snprintf(probe, sizeof probe, "blk%d", i); /* another copy: compared by content */
        CHECK(lb__names_find(&t, probe) == i);
    }
    CHECK(lb__names_find(&t, "blk") == -1);
    CHECK(lb__names_find(&t, "blk5000") == -1);
    CHECK(lb__names_find(&t, "BLK1") == -1); /* case-sensitive */
    /* add keeps the first value and reports it; put replaces. */
    CHECK(lb__names_add(&t, "blk3", 4, 99) == 3);
    CHECK(lb__names_find(&t, "blk3") == 3);
    CHECK(lb__names_put(&t, "blk3", 4, 42) == LB_OK);
    CHECK(lb__names_find(&t, "blk3") == 42);
    CHECK(t.n == N);
    /* A prefix of a longer string is a key of its own ("blk12" in "blk12.y"). */
    CHECK(lb__names_get(&t, "blk12.y", 5) == 12);
    CHECK(lb__names_get(&t, "blk12.y", 4) == 1);
    CHECK(lb__names_get(&t, "", 0) == -1);
    CHECK(lb__names_add(&t, "", 0, 7) == -1);
    CHECK(lb__names_get(&t, "x", 0) == 7);
    lb__names_free(&t);
    CHECK(t.n == 0 && t.cap == 0);
    CHECK(lb__names_find(&t, "blk1") == -1);
    lb__names_free(&t); /* twice is harmless */
    lb__names_free(NULL);
}

static void test_suggest(void)
{
    static const char *const types[] = {"TransferFcn", "StateSpace", "Gain", "Sum",
                                        "Integrator",  "Saturation", NULL,   "UnitDelay"};
    static const char *const ports[] = {"u1", "u2", "y"};
    static const char *const tie[] = {"ab", "ac"};
    char buf[64];
    CHECK(lb__edit_distance("TransferFnc", "TransferFcn") == 1); /* one transposition */
    CHECK(lb__edit_distance("gain", "Gain") == 0);               /* case is ignored */
    CHECK(lb__edit_distance("", "abc") == 3);
    CHECK(lb__edit_distance("kitten", "sitting") == 3);
    CHECK(strcmp(lb__suggest("TransferFnc", types, 8), "TransferFcn") == 0);
    CHECK(strcmp(lb__suggest("intgrator", types, 8), "Integrator") == 0);
    CHECK(strcmp(lb__suggest("k", (const char *const[]){"K", "multiplication"}, 2), "K") == 0);
    /* Too far to be a typo: nothing. The limit grows with the length. */
    CHECK(lb__suggest("Foo", types, 8) == NULL);
    CHECK(lb__suggest("Gian", types, 8) != NULL); /* distance 1 at length 4 */
    CHECK(lb__suggest("Gxyn", types, 8) == NULL); /* distance 2 at length 4 */
    /* A tie between different names suggests neither. */
    CHECK(lb__suggest("aa", tie, 2) == NULL);
    CHECK(lb__suggest("u3", ports, 3) == NULL); /* u1 and u2 tie */
    CHECK(lb__suggest("x", ports, 0) == NULL);
    CHECK(strcmp(lb__suggest_text(buf, sizeof buf, "Sun", types, 8), "; did you mean 'Sum'?") == 0);
    CHECK(strcmp(lb__suggest_text(buf, sizeof buf, "Zzzzzz", types, 8), "") == 0);
    /* Long names compare by plain equality (case-insensitive). */
    {
        char a[80], b[80];
        memset(a, 'x', 70);
        a[70] = 0;
        memcpy(b, a, 71);
        b[3] = 'X';
        CHECK(lb__edit_distance(a, b) == 0);
        b[3] = 'y';
        CHECK(lb__edit_distance(a, b) > 3);
    }
}

int main(void)
{
    test_index();
    test_suggest();
    return lb_test_report("test_names");
}
