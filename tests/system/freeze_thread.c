// freeze_thread TID SECONDS: stops one thread of a running process, and only that thread,
// for SECONDS, as a stage stuck on a frame would be (a driver call that never returns, a
// livelock), while the process's other threads run on. The system test uses it to stall
// stepguard's sg-match stage: the service must notice (FAULT=stall STAGE=match), stop
// feeding the watchdog, and be restarted by systemd. SIGSTOP cannot do this: it stops
// every thread of the process.
//
// The thread is seized with ptrace and interrupted the moment /proc says it is running
// (R), so that it stops inside a frame's work rather than while waiting for a frame, which
// the service rightly does not count as a stall. Exits 0 once it has held the thread for
// SECONDS or the process has gone, 1 on a usage or ptrace error.
#define _GNU_SOURCE
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

// The state letter of /proc/TID/stat ("R", "S", ...), or 0 if the thread is gone.
static char thread_state(pid_t tid) {
  char path[64], line[512];
  snprintf(path, sizeof path, "/proc/%d/stat", (int)tid);
  FILE* file = fopen(path, "r");
  if (!file)
    return 0;
  const size_t n = fread(line, 1, sizeof line - 1, file);
  fclose(file);
  line[n] = '\0';
  const char* end = strrchr(line, ')');  // the name may hold spaces and parentheses
  return end && end[1] == ' ' ? end[2] : 0;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: freeze_thread TID SECONDS\n");
    return 1;
  }
  const pid_t tid = (pid_t)atoi(argv[1]);
  const unsigned seconds = (unsigned)atoi(argv[2]);
  if (ptrace(PTRACE_SEIZE, tid, NULL, NULL) != 0) {
    fprintf(stderr, "freeze_thread: PTRACE_SEIZE %d: %s\n", (int)tid, strerror(errno));
    return 1;
  }
  // Up to 10 s of polling every 0.2 ms for the thread to be on a CPU.
  const struct timespec poll = {0, 200000};
  for (int i = 0; i < 50000 && thread_state(tid) != 'R'; ++i)
    nanosleep(&poll, NULL);
  const char state = thread_state(tid);
  if (ptrace(PTRACE_INTERRUPT, tid, NULL, NULL) != 0) {
    fprintf(stderr, "freeze_thread: PTRACE_INTERRUPT %d: %s\n", (int)tid, strerror(errno));
    return 1;
  }
  int status = 0;
  if (waitpid(tid, &status, __WALL) != tid) {
    fprintf(stderr, "freeze_thread: waitpid %d: %s\n", (int)tid, strerror(errno));
    return 1;
  }
  printf("freeze_thread: thread %d stopped (it was %c)\n", (int)tid, state ? state : '?');
  fflush(stdout);
  // Held until the time is up. A signal meant for the thread (systemd's SIGABRT when the
  // watchdog fires may pick it out of the process) is passed on at once, so that the
  // process dies as it would without the tracer; then the freeze is over.
  const struct timespec tick = {0, 10000000};
  for (unsigned i = 0; i < seconds * 100u; ++i) {
    const pid_t got = waitpid(tid, &status, __WALL | WNOHANG);
    if (got == tid && (WIFEXITED(status) || WIFSIGNALED(status)))
      return 0;
    if (got == tid && WIFSTOPPED(status) && WSTOPSIG(status) != SIGTRAP) {
      ptrace(PTRACE_CONT, tid, NULL, (void*)(long)WSTOPSIG(status));
      return 0;
    }
    if (got < 0)
      return 0;  // the thread is gone
    nanosleep(&tick, NULL);
  }
  ptrace(PTRACE_DETACH, tid, NULL, NULL);
  return 0;
}
