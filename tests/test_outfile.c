/*
 * test_outfile.c - umb_outfile: what an output path may be, exclusive temporaries that follow
 * no planted link, all-or-none publication, write errors, and the signal cleanup.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "io/outfile.h"

static char dir[512];

static const char *in_dir(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
    return buf;
}

/* Entries of dir whose name contains ".tmp." (temporaries left behind). */
static int temps_left(void)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += strstr(e->d_name, ".tmp.") != NULL && strncmp(e->d_name, "planted", 7) != 0 &&
             strncmp(e->d_name, ".planted", 8) != 0;
    if (d)
        closedir(d);
    return n;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static int read_equals(const char *path, const char *text)
{
    char buf[256] = "";
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return strcmp(buf, text) == 0;
}

static void test_check(void)
{
    char p[700], p2[700], err[2048];
    CHECK(umb_output_check(in_dir(p, sizeof p, "new.exr"), err, sizeof err) == 0);
    CHECK(access(p, F_OK) != 0 && temps_left() == 0); /* the probe is gone */
    write_file(p, "old");
    CHECK(umb_output_check(p, err, sizeof err) == 0); /* a regular file is replaced */
    CHECK(read_equals(p, "old"));

    CHECK(umb_output_check("", err, sizeof err) != 0 && strstr(err, "empty output path"));
    CHECK(umb_output_check(dir, err, sizeof err) != 0 && strstr(err, "a directory"));
    CHECK(umb_output_check(in_dir(p, sizeof p, "x.exr/"), err, sizeof err) != 0 &&
          strstr(err, "ends in '/'"));
    CHECK(umb_output_check("/dev/null", err, sizeof err) != 0 &&
          strstr(err, "/dev/null: cannot write: it is a character device"));
    struct stat st;
    CHECK(stat("/dev/null", &st) == 0 && S_ISCHR(st.st_mode));

    in_dir(p, sizeof p, "fifo");
    CHECK(mkfifo(p, 0600) == 0);
    CHECK(umb_output_check(p, err, sizeof err) != 0 && strstr(err, "it is a FIFO"));

    in_dir(p, sizeof p, "link.exr");
    CHECK(symlink("new.exr", p) == 0);
    CHECK_MSG(umb_output_check(p, err, sizeof err) != 0 && strstr(err, "symbolic link") &&
                  strstr(err, "'new.exr'"),
              "%s", err);

    /* a link among the directories above is followed */
    in_dir(p, sizeof p, "sub");
    CHECK(mkdir(p, 0755) == 0);
    in_dir(p2, sizeof p2, "sublink");
    CHECK(symlink("sub", p2) == 0);
    CHECK(umb_output_check(in_dir(p, sizeof p, "sublink/a.exr"), err, sizeof err) == 0);

    CHECK(umb_output_check(in_dir(p, sizeof p, "missing/a.exr"), err, sizeof err) != 0 &&
          strstr(err, "directory") && strstr(err, strerror(ENOENT)));
    CHECK(umb_output_check(in_dir(p, sizeof p, "new.exr/a.exr"), err, sizeof err) != 0);
    CHECK_MSG(umb_output_check("/proc/x.exr", err, sizeof err) != 0, "%s", err);

    /* control bytes in a path are escaped in the message */
    CHECK(umb_output_check("/nonexistent\x1b]0;x\a/a.exr", err, sizeof err) != 0 &&
          !strchr(err, '\x1b') && strstr(err, "\\x1b"));
    CHECK(temps_left() == 0);
}

static void test_distinct(void)
{
    char a[700], b[700], c[700], err[2048];
    in_dir(a, sizeof a, "o.exr");
    snprintf(b, sizeof b, "%s/./o.exr", dir);
    const char *same[2] = {a, b};
    CHECK(umb_output_check_distinct(same, 2, NULL, 0, err, sizeof err) != 0 &&
          strstr(err, "also the output"));
    in_dir(c, sizeof c, "o.json");
    const char *two[3] = {a, NULL, c};
    CHECK(umb_output_check_distinct(two, 3, NULL, 0, err, sizeof err) == 0);

    /* an output that is an input: same name, another name of it, or a hard link */
    char scene[700], alias[700], hard[700];
    in_dir(scene, sizeof scene, "scene.yaml");
    write_file(scene, "{}\n");
    snprintf(alias, sizeof alias, "%s/sub/../scene.yaml", dir);
    in_dir(hard, sizeof hard, "hard.yaml");
    CHECK(link(scene, hard) == 0);
    const char *in[2] = {NULL, scene};
    const char *o1[1] = {alias}, *o2[1] = {hard}, *o3[1] = {a};
    CHECK(umb_output_check_distinct(o1, 1, in, 2, err, sizeof err) != 0 &&
          strstr(err, "is the input"));
    CHECK(umb_output_check_distinct(o2, 1, in, 2, err, sizeof err) != 0);
    CHECK(umb_output_check_distinct(o3, 1, in, 2, err, sizeof err) == 0);
}

static void test_write_publish(void)
{
    char p[700], s[700], err[2048];
    in_dir(p, sizeof p, "pub.exr");
    in_dir(s, sizeof s, "pub.json");
    write_file(p, "old");

    /* a link planted at the next temporary names is not followed nor removed */
    char victim[700], planted[UMB_OUTFILE_PATH_MAX];
    in_dir(victim, sizeof victim, "victim");
    write_file(victim, "precious");
    umb_outfile f, g;
    CHECK(umb_outfile_open(&f, p, err, sizeof err) == 0);
    unsigned n = 0;
    const char *dot = strrchr(f.tmp, '.');
    CHECK(dot && sscanf(dot + 1, "%u", &n) == 1);
    for (unsigned k = n + 1; k < n + 4; k++) {
        snprintf(planted, sizeof planted, "%s/.pub.json.tmp.%ld.%u", dir, (long)getpid(), k);
        CHECK(symlink(victim, planted) == 0);
    }
    CHECK(umb_outfile_open(&g, s, err, sizeof err) == 0);
    CHECK(strcmp(f.tmp, g.tmp) != 0 && f.tmp[strlen(dir) + 1] == '.');
    CHECK(umb_outfile_write(&f, "new", 3, err, sizeof err) == 0);
    CHECK(umb_outfile_write(&g, "{}", 2, err, sizeof err) == 0);
    CHECK(umb_outfile_pwrite(&g, "[]", 2, 0, err, sizeof err) == 0);
    CHECK(read_equals(victim, "precious"));
    struct stat st;
    for (unsigned k = n + 1; k < n + 4; k++) {
        snprintf(planted, sizeof planted, "%s/.pub.json.tmp.%ld.%u", dir, (long)getpid(), k);
        CHECK(lstat(planted, &st) == 0 && S_ISLNK(st.st_mode));
        unlink(planted);
    }
    CHECK(read_equals(p, "old")); /* nothing published yet */
    CHECK(umb_outfile_finish(&f, err, sizeof err) == 0);
    CHECK(umb_outfile_finish(&g, err, sizeof err) == 0);
    umb_outfile *both[2] = {&f, &g};
    CHECK_MSG(umb_outfile_publish(both, 2, err, sizeof err) == 0, "%s", err);
    CHECK(read_equals(p, "new") && read_equals(s, "[]"));
    mode_t mask = umask(022);
    umask(mask);
    CHECK(stat(p, &st) == 0 && (st.st_mode & 0777) == (0666 & ~mask));
    CHECK(temps_left() == 0);

    /* one not finished: nothing published, both temporaries removed */
    CHECK(umb_outfile_open(&f, p, err, sizeof err) == 0);
    CHECK(umb_outfile_open(&g, s, err, sizeof err) == 0);
    CHECK(umb_outfile_write(&f, "newer", 5, err, sizeof err) == 0);
    CHECK(umb_outfile_finish(&f, err, sizeof err) == 0);
    CHECK(umb_outfile_publish(both, 2, err, sizeof err) != 0 && err[0]);
    CHECK(read_equals(p, "new") && read_equals(s, "[]") && temps_left() == 0);
    umb_outfile_discard(&f);
    umb_outfile_discard(&g); /* twice is harmless */

    /* a directory put at the path after the check: refused at publication, nothing left */
    char d[700];
    in_dir(d, sizeof d, "late");
    CHECK(umb_outfile_open(&f, d, err, sizeof err) == 0);
    CHECK(mkdir(d, 0755) == 0);
    CHECK(umb_outfile_finish(&f, err, sizeof err) == 0);
    umb_outfile *one[1] = {&f};
    CHECK(umb_outfile_publish(one, 1, err, sizeof err) != 0 && strstr(err, "a directory"));
    CHECK(temps_left() == 0);

    /* a write error (file size limit): one line naming the final path and the reason */
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim, small;
    CHECK(getrlimit(RLIMIT_FSIZE, &lim) == 0);
    small = lim;
    small.rlim_cur = 1024;
    CHECK(umb_outfile_open(&f, p, err, sizeof err) == 0);
    CHECK(setrlimit(RLIMIT_FSIZE, &small) == 0);
    static char big[4096];
    const int rc = umb_outfile_write(&f, big, sizeof big, err, sizeof err);
    CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
    signal(SIGXFSZ, SIG_DFL);
    CHECK(rc != 0 && strncmp(err, p, strlen(p)) == 0 && strstr(err, strerror(EFBIG)) &&
          !strchr(err, '\n'));
    umb_outfile_discard(&f);
    CHECK(read_equals(p, "new") && temps_left() == 0);
}

/* A signal with a temporary open: removed, and the child ends by that signal. */
static void test_signals(void)
{
    const int sigs[3] = {SIGINT, SIGTERM, SIGHUP};
    for (int k = 0; k < 3; k++) {
        fflush(NULL);
        pid_t pid = fork();
        CHECK(pid >= 0);
        if (pid == 0) {
            char p[700], err[512];
            umb_signals_install();
            umb_outfile f;
            if (umb_outfile_open(&f, in_dir(p, sizeof p, "sig.exr"), err, sizeof err) != 0)
                _exit(3);
            raise(sigs[k]);
            _exit(4);
        }
        int status = 0;
        CHECK(waitpid(pid, &status, 0) == pid);
        CHECK_MSG(WIFSIGNALED(status) && WTERMSIG(status) == sigs[k], "status %d", status);
        CHECK(temps_left() == 0);
    }
    /* an inherited SIG_IGN stays: the child survives SIGHUP */
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        signal(SIGHUP, SIG_IGN);
        umb_signals_install();
        raise(SIGHUP);
        _exit(7);
    }
    int status = 0;
    CHECK(waitpid(pid, &status, 0) == pid);
    CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 7, "status %d", status);
}

int main(void)
{
    snprintf(dir, sizeof dir, "%s/outfile-test-XXXXXX", UMBRA_BINARY_DIR);
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    test_check();
    test_distinct();
    test_write_publish();
    test_signals();
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (check_failures == 0 && system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
    CHECK_DONE();
}
