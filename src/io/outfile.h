/*
 * outfile.h - publishing output files: checked before any work, written under a hidden
 * temporary name beside the target, renamed into place only when complete, all of a run's
 * outputs or none, and removed when a signal ends the program.
 *
 * What an output path may be (decided here, for every program):
 *   - a new name in an existing, writable directory, or an existing regular file (replaced);
 *   - not a directory, device, FIFO or socket, and not a path ending in '/';
 *   - not a symbolic link: umbra replaces files, and renaming over a link would replace the
 *     link rather than what it points to, so a link is refused with a line naming its target
 *     (a symbolic link among the directories above the file is followed as usual);
 *   - not the same file as one of the run's inputs or another of its outputs.
 * Temporary names are "<dir>/.<base>.tmp.<pid>.<n>", created with O_CREAT|O_EXCL|O_NOFOLLOW,
 * never reopened by name; after SIGKILL (which no program can catch) such a file may remain.
 */
#ifndef UMBRA_OUTFILE_H
#define UMBRA_OUTFILE_H

#include <stddef.h>
#include <stdint.h>

#define UMB_OUTFILE_PATH_MAX 4096

typedef struct {
    const char *path;                 /* final name (caller-owned, outlives the outfile) */
    char tmp[UMB_OUTFILE_PATH_MAX];   /* temporary name while it exists, else "" */
    int fd;                           /* open temporary, -1 once closed */
    int slot;                         /* signal-handler registry slot, -1 if none */
} umb_outfile;

/* Before any work: refuses (-1, one line in err) a path that cannot be published as above,
 * including a directory that does not accept a new file (a probe temporary is created there and
 * removed). 0 when the path is fine. */
int umb_output_check(const char *path, char *err, size_t errlen);

/* Refuses (-1, one line) when two of outputs[0..nout) name the same file, or an output names
 * one of inputs[0..nin) (same path, or the same device and inode for files that exist). NULL
 * entries are skipped. */
int umb_output_check_distinct(const char *const *outputs, int nout, const char *const *inputs,
                              int nin, char *err, size_t errlen);

/* Creates the temporary for path exclusively (mode 0666 less the umask) and registers it for
 * removal by the signal handlers. 0, or -1 with err (nothing is left behind). */
int umb_outfile_open(umb_outfile *f, const char *path, char *err, size_t errlen);

/* Writes all n bytes (at offset for the p-variant), retrying short writes and EINTR. A failure
 * (ENOSPC, EFBIG, EIO, ...) gives -1 and err naming the final path and the reason. */
int umb_outfile_write(umb_outfile *f, const void *buf, size_t n, char *err, size_t errlen);
int umb_outfile_pwrite(umb_outfile *f, const void *buf, size_t n, uint64_t offset, char *err,
                       size_t errlen);

/* Closes the temporary, checking the close (a full disk or quota can be reported there). */
int umb_outfile_finish(umb_outfile *f, char *err, size_t errlen);

/* Renames every finished temporary into place, in order. If one rename fails, those not yet
 * published are removed and -1 is returned with err. */
int umb_outfile_publish(umb_outfile *const *files, int n, char *err, size_t errlen);

/* Removes the temporary, if any, and forgets it. Safe to call twice. */
void umb_outfile_discard(umb_outfile *f);

/* Removes every registered temporary (async-signal-safe: for a program's own handlers of
 * other signals, e.g. SIGXFSZ in a test). The temporaries stay registered. */
void umb_outfile_remove_all(void);

/* Handlers for SIGINT, SIGTERM and SIGHUP that remove every registered temporary and then end
 * the program by the same signal (so the shell sees 128 + N). A signal ignored when the
 * program started (nohup, a job control shell) stays ignored. Call once, early in main.
 * SIGXFSZ, when it has its default action, is ignored, so that a file size limit (ulimit -f)
 * fails a write with EFBIG, reported and cleaned up like a full disk. */
void umb_signals_install(void);

#endif
