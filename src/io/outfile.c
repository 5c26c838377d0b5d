/*
 * outfile.c - umb_outfile: checked output paths, exclusive hidden temporaries, all-or-none
 * publication, and the signal handlers that remove unfinished temporaries.
 *
 * The registry of live temporaries is a fixed array that a signal handler may read: a slot's
 * name is complete before its flag is raised (signal fences), and the flag drops before the
 * name changes, so the handler never unlinks a torn name. Slots are claimed with an atomic
 * exchange so that threads may open outputs concurrently.
 */
#include "io/outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/escape.h"

/* More than any program keeps open at once (a render's EXR and stats, tonemap's outputs). */
#define SLOTS 64

static struct {
    atomic_int claimed;
    volatile sig_atomic_t live;
    char name[UMB_OUTFILE_PATH_MAX];
} registry[SLOTS];

static atomic_uint temp_counter;

/* The signals whose handlers clean up; blocked while a temporary changes state, so that a
 * handler sees either no file or a registered one (and never someone else's file). */
static const int cleanup_signals[] = {SIGINT, SIGTERM, SIGHUP};
#define NSIGNALS ((int)(sizeof cleanup_signals / sizeof *cleanup_signals))

static void block_signals(sigset_t *old)
{
    sigset_t set;
    sigemptyset(&set);
    for (int k = 0; k < NSIGNALS; k++)
        sigaddset(&set, cleanup_signals[k]);
    pthread_sigmask(SIG_BLOCK, &set, old);
}

static void restore_signals(const sigset_t *old)
{
    pthread_sigmask(SIG_SETMASK, old, NULL);
}

static int slot_claim(const char *name)
{
    for (int s = 0; s < SLOTS; s++) {
        if (atomic_exchange(&registry[s].claimed, 1) == 0) {
            registry[s].live = 0;
            atomic_signal_fence(memory_order_seq_cst);
            memcpy(registry[s].name, name, strlen(name) + 1);
            atomic_signal_fence(memory_order_seq_cst);
            registry[s].live = 1;
            return s;
        }
    }
    return -1;
}

static void slot_release(int s)
{
    if (s < 0 || s >= SLOTS)
        return;
    registry[s].live = 0;
    atomic_signal_fence(memory_order_seq_cst);
    atomic_store(&registry[s].claimed, 0);
}

void umb_outfile_remove_all(void)
{
    for (int s = 0; s < SLOTS; s++)
        if (registry[s].live) {
            atomic_signal_fence(memory_order_seq_cst);
            unlink(registry[s].name); /* async-signal-safe */
        }
}

/* ---- messages ---- */

/* A path quoted for a message: command-line text may hold control bytes too. */
static const char *q(char *buf, size_t n, const char *path)
{
    return umb_escape(buf, n, path, (size_t)-1);
}

static int fail_errno(char *err, size_t errlen, const char *path, const char *what, int e)
{
    if (err && errlen) {
        char p[1024];
        snprintf(err, errlen, "%s: cannot write: %s%s", q(p, sizeof p, path), what,
                 strerror(e));
    }
    return -1;
}

/* ---- checks ---- */

static const char *kind_of(mode_t m)
{
    if (S_ISDIR(m)) return "a directory";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

/* Refuses an existing path that is not a regular file (a symbolic link included). */
static int check_existing(const char *path, char *err, size_t errlen)
{
    struct stat st;
    char p[1024];
    if (lstat(path, &st) != 0) {
        if (errno == ENOENT)
            return 0;
        return fail_errno(err, errlen, path, "", errno);
    }
    if (S_ISREG(st.st_mode))
        return 0;
    if (S_ISLNK(st.st_mode)) {
        char target[UMB_OUTFILE_PATH_MAX], t[1024];
        ssize_t n = readlink(path, target, sizeof target - 1);
        target[n > 0 ? n : 0] = '\0';
        if (err && errlen)
            snprintf(err, errlen,
                     "%s: cannot write: it is a symbolic link (to '%s'); umbra replaces files, "
                     "so name the file itself (allowed: a regular file or a new name)",
                     q(p, sizeof p, path), umb_escape(t, sizeof t, target, (size_t)-1));
        return -1;
    }
    if (err && errlen)
        snprintf(err, errlen, "%s: cannot write: it is %s (allowed: a regular file or a new name)",
                 q(p, sizeof p, path), kind_of(st.st_mode));
    return -1;
}

/* At publication: the path is missing, a regular file or a link (the rename replaces the
 * link itself); anything else that appeared since the check is refused. */
static int check_replaceable(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (lstat(path, &st) == 0 && S_ISLNK(st.st_mode))
        return 0;
    return check_existing(path, err, errlen);
}

int umb_output_check(const char *path, char *err, size_t errlen)
{
    char p[1024];
    if (err && errlen)
        err[0] = '\0';
    if (!path || !path[0]) {
        if (err && errlen)
            snprintf(err, errlen, "empty output path (allowed: a file name)");
        return -1;
    }
    const size_t len = strlen(path);
    if (path[len - 1] == '/') {
        if (err && errlen)
            snprintf(err, errlen, "%s: cannot write: the path ends in '/' (allowed: a file name)",
                     q(p, sizeof p, path));
        return -1;
    }
    if (len >= UMB_OUTFILE_PATH_MAX)
        return fail_errno(err, errlen, path, "", ENAMETOOLONG);
    if (check_existing(path, err, errlen) != 0)
        return -1;
    /* The directory must accept a new file: a probe temporary, created and removed. */
    umb_outfile probe;
    char perr[1024];
    if (umb_outfile_open(&probe, path, perr, sizeof perr) != 0) {
        if (err && errlen)
            snprintf(err, errlen, "%s", perr);
        return -1;
    }
    umb_outfile_discard(&probe);
    return 0;
}

/* Where a path's file is or would be: its directory's device and inode plus its last name;
 * and the file's own identity when it exists. */
typedef struct {
    int have_dir, have_file;
    dev_t ddev, fdev;
    ino_t dino, fino;
    const char *base;
} place;

static void locate(const char *path, place *pl)
{
    memset(pl, 0, sizeof *pl);
    struct stat st;
    if (stat(path, &st) == 0) {
        pl->have_file = 1;
        pl->fdev = st.st_dev;
        pl->fino = st.st_ino;
    }
    const char *slash = strrchr(path, '/');
    pl->base = slash ? slash + 1 : path;
    char dir[UMB_OUTFILE_PATH_MAX];
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == path)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    if (stat(dir, &st) == 0) {
        pl->have_dir = 1;
        pl->ddev = st.st_dev;
        pl->dino = st.st_ino;
    }
}

static int same_place(const char *a, const place *pa, const char *b, const place *pb)
{
    if (strcmp(a, b) == 0)
        return 1;
    if (pa->have_file && pb->have_file && pa->fdev == pb->fdev && pa->fino == pb->fino)
        return 1;
    return pa->have_dir && pb->have_dir && pa->ddev == pb->ddev && pa->dino == pb->dino &&
           strcmp(pa->base, pb->base) == 0;
}

int umb_output_check_distinct(const char *const *outputs, int nout, const char *const *inputs,
                              int nin, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (nout <= 0)
        return 0;
    place *po = calloc((size_t)nout, sizeof *po);
    if (!po) {
        if (err && errlen)
            snprintf(err, errlen, "out of memory checking %d output paths", nout);
        return -1;
    }
    for (int i = 0; i < nout; i++)
        if (outputs[i])
            locate(outputs[i], &po[i]);
    int rc = 0;
    char a[1024], b[1024];
    for (int i = 0; i < nout && !rc; i++) {
        if (!outputs[i])
            continue;
        for (int j = 0; j < i && !rc; j++)
            if (outputs[j] && same_place(outputs[i], &po[i], outputs[j], &po[j])) {
                if (err && errlen)
                    snprintf(err, errlen,
                             "%s: cannot write: it is also the output '%s' (allowed: a "
                             "different file for each output)",
                             q(a, sizeof a, outputs[i]), q(b, sizeof b, outputs[j]));
                rc = -1;
            }
        for (int k = 0; k < nin && !rc; k++) {
            if (!inputs[k])
                continue;
            place pi;
            locate(inputs[k], &pi);
            if (same_place(outputs[i], &po[i], inputs[k], &pi)) {
                if (err && errlen)
                    snprintf(err, errlen,
                             "%s: cannot write: it is the input '%s', which the run reads "
                             "(allowed: a file that is not one of the inputs)",
                             q(a, sizeof a, outputs[i]), q(b, sizeof b, inputs[k]));
                rc = -1;
            }
        }
    }
    free(po);
    return rc;
}

/* ---- the temporary ---- */

int umb_outfile_open(umb_outfile *f, const char *path, char *err, size_t errlen)
{
    f->path = path;
    f->tmp[0] = '\0';
    f->fd = -1;
    f->slot = -1;
    if (err && errlen)
        err[0] = '\0';
    if (!path || !path[0]) {
        if (err && errlen)
            snprintf(err, errlen, "empty output path (allowed: a file name)");
        return -1;
    }
    const char *slash = strrchr(path, '/');
    const size_t dirlen = slash ? (size_t)(slash - path + 1) : 0;
    const char *base = path + dirlen;
    if (!base[0])
        return fail_errno(err, errlen, path, "", EISDIR);

    sigset_t old;
    int e = EEXIST;
    for (int tries = 0; tries < 1000 && e == EEXIST; tries++) {
        char name[UMB_OUTFILE_PATH_MAX];
        const unsigned n = atomic_fetch_add(&temp_counter, 1u);
        const int len = snprintf(name, sizeof name, "%.*s.%s.tmp.%ld.%u", (int)dirlen, path, base,
                                 (long)getpid(), n);
        if (len < 0 || (size_t)len >= sizeof name)
            return fail_errno(err, errlen, path, "", ENAMETOOLONG);
        block_signals(&old);
        /* O_NOFOLLOW with O_EXCL: a planted link (or anything else) at the name is EEXIST,
         * never followed, never removed: the next number is tried. */
        const int fd = open(name, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0) {
            e = errno;
            restore_signals(&old);
            continue;
        }
        const int s = slot_claim(name);
        if (s < 0) {
            unlink(name);
            close(fd);
            restore_signals(&old);
            if (err && errlen) {
                char p[1024];
                snprintf(err, errlen, "%s: cannot write: more than %d outputs open at once",
                         q(p, sizeof p, path), SLOTS);
            }
            return -1;
        }
        memcpy(f->tmp, name, (size_t)len + 1);
        f->fd = fd;
        f->slot = s;
        restore_signals(&old);
        return 0;
    }
    if (e == ENOENT || e == ENOTDIR || e == EACCES || e == EROFS || e == EPERM) {
        /* about the directory, not the file: name it */
        char d[UMB_OUTFILE_PATH_MAX];
        snprintf(d, sizeof d, "%.*s", dirlen ? (int)(dirlen > 1 ? dirlen - 1 : 1) : 1,
                 dirlen ? path : ".");
        char what[UMB_OUTFILE_PATH_MAX + 64], dq[1024];
        struct stat st;
        /* /proc and the like: the directory is there but creating a file gives ENOENT */
        const int there = e == ENOENT && stat(d, &st) == 0 && S_ISDIR(st.st_mode);
        snprintf(what, sizeof what, "directory '%s'%s: ", q(dq, sizeof dq, d),
                 there ? " does not accept new files" : "");
        return fail_errno(err, errlen, path, what, e);
    }
    return fail_errno(err, errlen, path, "", e);
}

/* Writes all n bytes, at the file position (offset < 0) or at offset, across short writes and
 * EINTR. */
static int write_all(umb_outfile *f, const void *buf, size_t n, int64_t offset, char *err,
                     size_t errlen)
{
    const char *p = buf;
    size_t done = 0;
    if (f->fd < 0)
        return fail_errno(err, errlen, f->path, "", EBADF);
    while (done < n) {
        const ssize_t w = offset < 0 ? write(f->fd, p + done, n - done)
                                     : pwrite(f->fd, p + done, n - done, (off_t)(offset + done));
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return fail_errno(err, errlen, f->path, "", w < 0 ? errno : EIO);
        done += (size_t)w;
    }
    return 0;
}

int umb_outfile_write(umb_outfile *f, const void *buf, size_t n, char *err, size_t errlen)
{
    return write_all(f, buf, n, -1, err, errlen);
}

int umb_outfile_pwrite(umb_outfile *f, const void *buf, size_t n, uint64_t offset, char *err,
                       size_t errlen)
{
    if (offset > (uint64_t)INT64_MAX - n)
        return fail_errno(err, errlen, f->path, "", f->fd < 0 ? EBADF : EFBIG);
    return write_all(f, buf, n, (int64_t)offset, err, errlen);
}

int umb_outfile_finish(umb_outfile *f, char *err, size_t errlen)
{
    if (f->fd < 0)
        return fail_errno(err, errlen, f->path, "", EBADF);
    int rc = 0;
    /* Durable before the rename publishes it; a network file system may report ENOSPC or EIO
     * only here or at close. */
    if (fsync(f->fd) != 0 && errno != EINVAL)
        rc = fail_errno(err, errlen, f->path, "", errno);
    if (close(f->fd) != 0 && rc == 0 && errno != EINTR)
        rc = fail_errno(err, errlen, f->path, "", errno);
    f->fd = -1;
    return rc;
}

int umb_outfile_publish(umb_outfile *const *files, int n, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    int rc = 0;
    for (int i = 0; i < n && rc == 0; i++) {
        if (!files[i]->tmp[0] || files[i]->fd >= 0)
            rc = fail_errno(err, errlen, files[i]->path, "not finished: ", EBADF);
        /* What the path became since the check (a device, a directory) is refused here too;
         * a link planted meanwhile is replaced by the rename, its target untouched. */
        else
            rc = check_replaceable(files[i]->path, err, errlen);
    }
    sigset_t old;
    block_signals(&old);
    int i = 0;
    for (; i < n && rc == 0; i++) {
        if (rename(files[i]->tmp, files[i]->path) != 0) {
            rc = fail_errno(err, errlen, files[i]->path, "", errno);
            break;
        }
        slot_release(files[i]->slot);
        files[i]->slot = -1;
        files[i]->tmp[0] = '\0';
    }
    for (; i < n; i++)
        umb_outfile_discard(files[i]);
    restore_signals(&old);
    return rc;
}

void umb_outfile_discard(umb_outfile *f)
{
    if (!f)
        return;
    sigset_t old;
    block_signals(&old);
    if (f->fd >= 0) {
        close(f->fd);
        f->fd = -1;
    }
    if (f->tmp[0]) {
        unlink(f->tmp);
        f->tmp[0] = '\0';
    }
    slot_release(f->slot);
    f->slot = -1;
    restore_signals(&old);
}

/* ---- signals ---- */

static void on_cleanup_signal(int sig)
{
    umb_outfile_remove_all();
    /* End by the same signal, so the parent sees it (128 + N in a shell). */
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, NULL);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, sig);
    pthread_sigmask(SIG_UNBLOCK, &set, NULL);
    raise(sig);
    _exit(128 + sig);
}

void umb_signals_install(void)
{
    for (int k = 0; k < NSIGNALS; k++) {
        struct sigaction old;
        if (sigaction(cleanup_signals[k], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
            continue; /* nohup and friends: stays ignored */
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_cleanup_signal;
        sigemptyset(&sa.sa_mask);
        for (int j = 0; j < NSIGNALS; j++)
            sigaddset(&sa.sa_mask, cleanup_signals[j]);
        sigaction(cleanup_signals[k], &sa, NULL);
    }
    /* A file size limit (ulimit -f) then fails the write with EFBIG, which is reported and
     * cleaned up, instead of killing the program with its temporary left behind. */
    struct sigaction old;
    if (sigaction(SIGXFSZ, NULL, &old) == 0 && old.sa_handler == SIG_DFL) {
        struct sigaction ign;
        memset(&ign, 0, sizeof ign);
        ign.sa_handler = SIG_IGN;
        sigemptyset(&ign.sa_mask);
        sigaction(SIGXFSZ, &ign, NULL);
    }
}
