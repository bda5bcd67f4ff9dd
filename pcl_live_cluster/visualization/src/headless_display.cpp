/*
 * pcl_live_cluster - private Xvfb for headless VTK rendering.
 */
#include <pcl/console/print.h>

#include <dlfcn.h>
#include <fcntl.h>
#include <pcl_live_cluster/visualization/headless_display.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>

namespace pcl {
namespace live_cluster {
namespace {
/** libX11, loaded once on first use (at run time, so building needs no X11
 * headers or link flag; VTK loads it anyway); null functions when absent. */
struct X11Functions {
  using OpenFn = void* (*)(const char*);
  using CloseFn = int (*) (void*);
  OpenFn open = nullptr;
  CloseFn close = nullptr;

  X11Functions()
  {
    void* lib = ::dlopen ("libX11.so.6", RTLD_NOW | RTLD_LOCAL);
    if (!lib)
      return;
    open = reinterpret_cast<OpenFn> (::dlsym (lib, "XOpenDisplay"));
    close = reinterpret_cast<CloseFn> (::dlsym (lib, "XCloseDisplay"));
    if (!open || !close)
      open = nullptr;
  }
};

const X11Functions&
x11 ()
{
  static const X11Functions f;
  return f;
}

bool
isExecutable (const std::string& path)
{
  struct stat st;
  return ::stat (path.c_str(), &st) == 0 && S_ISREG (st.st_mode) &&
         ::access (path.c_str(), X_OK) == 0;
}
} // namespace

XConnection::XConnection (const std::string& name)
{
  const X11Functions& f = x11();
  if (f.open && !name.empty())
    display_ = f.open (name.c_str());
}

XConnection::~XConnection()
{
  if (display_)
    x11().close (display_);
}

HeadlessDisplay::HeadlessDisplay (int screen_width, int screen_height)
: screen_width_ (screen_width > 0 ? screen_width : 1280)
, screen_height_ (screen_height > 0 ? screen_height : 1024)
{}

HeadlessDisplay::~HeadlessDisplay() { stop(); }

bool
HeadlessDisplay::canOpen (const std::string& name)
{
  return XConnection (name).ok();
}

std::string
HeadlessDisplay::findXvfb()
{
  const char* path = std::getenv ("PATH");
  if (!path)
    return {};
  const std::string p (path);
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min (p.find (':', start), p.size());
    const std::string dir =
        end > start ? p.substr (start, end - start) : std::string (".");
    const std::string candidate = dir + "/Xvfb";
    if (isExecutable (candidate))
      return candidate;
    start = end + 1;
  }
  return {};
}

bool
HeadlessDisplay::startXvfb (const std::string& xvfb,
                            int display_number,
                            double timeout_s,
                            std::string& number,
                            std::string& why)
{
  int fds[2];
  if (::pipe (fds) != 0) {
    why = std::string ("pipe: ") + std::strerror (errno);
    return false;
  }
  const std::string display_arg = ":" + std::to_string (display_number);
  const std::string fd_arg = std::to_string (fds[1]);
  const std::string screen =
      std::to_string (screen_width_) + "x" + std::to_string (screen_height_) + "x24";
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close (fds[0]);
    ::close (fds[1]);
    why = std::string ("fork: ") + std::strerror (errno);
    return false;
  }
  if (pid == 0) {
    // Child: the server must not outlive us, even when we are killed.
    ::prctl (PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent)
      ::_exit (127);
    ::close (fds[0]);
    const int devnull = ::open ("/dev/null", O_RDWR);
    if (devnull >= 0) {
      ::dup2 (devnull, STDIN_FILENO);
      ::dup2 (devnull, STDOUT_FILENO);
      ::dup2 (devnull, STDERR_FILENO);
    }
    // Own process group: a terminal's Ctrl-C reaches it through PDEATHSIG
    // only, after the app has had the chance to clean up.
    ::setpgid (0, 0);
    // -noreset: by default the server resets when its last client leaves, and
    // a connection attempted during the reset fails (VTK then aborts); the
    // display probe is such a last client.
    ::execl (xvfb.c_str(),
             "Xvfb",
             display_arg.c_str(),
             "-displayfd",
             fd_arg.c_str(),
             "-screen",
             "0",
             screen.c_str(),
             "-nolisten",
             "tcp",
             "-noreset",
             static_cast<char*> (nullptr));
    ::_exit (127);
  }
  ::close (fds[1]);
  pid_ = pid;

  // With -displayfd, Xvfb writes the display number and a newline once it
  // accepts connections; end of file means it exited.
  number.clear();
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double> (timeout_s);
  bool done = false;
  while (!done) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds> (
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0)
      break;
    pollfd pfd{fds[0], POLLIN, 0};
    const int r = ::poll (&pfd, 1, static_cast<int> (left));
    if (r < 0 && errno == EINTR)
      continue;
    if (r <= 0)
      break;
    char buf[32];
    const ssize_t n = ::read (fds[0], buf, sizeof (buf));
    if (n <= 0)
      break;
    for (ssize_t i = 0; i < n; ++i)
      if (buf[i] == '\n')
        done = true;
      else if (!done)
        number.push_back (buf[i]);
  }
  ::close (fds[0]);
  if (!done || number.empty() ||
      number.find_first_not_of ("0123456789") != std::string::npos) {
    stop();
    number.clear();
    why = "Xvfb exited or timed out on " + display_arg;
    return false;
  }
  return true;
}

bool
HeadlessDisplay::ensure (std::string* error, double timeout_s)
{
  const auto fail = [error] (const std::string& why) {
    if (error)
      *error =
          why.empty() ? std::string (kHelp) : std::string (kHelp) + " (" + why + ")";
    return false;
  };
  if (held_ && held_->ok())
    return true;

  const char* env = std::getenv ("DISPLAY");
  const std::string current = env ? env : "";
  if (!current.empty()) {
    held_ = std::make_unique<XConnection> (current);
    if (held_->ok()) {
      display_ = current;
      return true;
    }
    held_.reset();
  }
  if (!x11().open)
    return fail ("libX11.so.6 cannot be loaded");
  const std::string xvfb = findXvfb();
  if (xvfb.empty())
    return fail (current.empty()
                     ? "DISPLAY is unset and Xvfb is not on PATH"
                     : "cannot open DISPLAY=" + current + " and Xvfb is not on PATH");
  if (!current.empty())
    PCL_WARN ("[pcl::live_cluster::HeadlessDisplay::ensure] cannot open DISPLAY=%s; "
              "starting a private Xvfb\n",
              current.c_str());

  // Display numbers from 90 up, clear of the usual :0 of a desktop and of
  // xvfb-run's 99 (which -a walks upwards from); a number whose lock file or
  // socket exists is skipped, and one lost to a race is simply the next try.
  std::string number, why = "no free display number in :90-:189";
  int attempts = 0;
  for (int n = 90; n < 190 && attempts < 8; ++n) {
    const std::string lock = "/tmp/.X" + std::to_string (n) + "-lock";
    const std::string socket = "/tmp/.X11-unix/X" + std::to_string (n);
    if (::access (lock.c_str(), F_OK) == 0 || ::access (socket.c_str(), F_OK) == 0)
      continue;
    ++attempts;
    if (startXvfb (xvfb, n, timeout_s, number, why))
      break;
  }
  if (number.empty())
    return fail ("Xvfb (" + xvfb + ") did not start: " + why);
  had_display_ = env != nullptr;
  previous_display_ = current;
  display_ = ":" + number;
  ::setenv ("DISPLAY", display_.c_str(), 1);
  set_env_ = true;
  held_ = std::make_unique<XConnection> (display_);
  if (!held_->ok()) {
    stop();
    return fail ("Xvfb started on " + display_ + " but refuses connections");
  }
  return true;
}

void
HeadlessDisplay::stop()
{
  held_.reset();
  if (pid_ > 0) {
    ::kill (pid_, SIGTERM);
    int status = 0;
    // Give the server a moment to remove its lock file and socket, then insist.
    bool reaped = false;
    for (int i = 0; i < 100 && !reaped; ++i) {
      reaped = ::waitpid (pid_, &status, WNOHANG) == pid_;
      if (!reaped)
        ::usleep (20000);
    }
    if (!reaped) {
      ::kill (pid_, SIGKILL);
      ::waitpid (pid_, &status, 0);
    }
    pid_ = -1;
  }
  if (set_env_) {
    if (had_display_)
      ::setenv ("DISPLAY", previous_display_.c_str(), 1);
    else
      ::unsetenv ("DISPLAY");
    set_env_ = false;
    display_.clear();
  }
}

} // namespace live_cluster
} // namespace pcl
