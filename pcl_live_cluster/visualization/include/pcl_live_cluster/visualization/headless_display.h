/*
 * pcl_live_cluster - an X display for VTK rendering on headless machines.
 * Debian's VTK 9.1 renders only through X and aborts when no display can be
 * opened, so the render paths secure a display before creating any VTK window.
 */
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>

namespace pcl {
namespace live_cluster {
/** \brief An open connection to an X server, closed when destroyed.
 *
 * Holding one while VTK connects matters: an X server resets when its last
 * client leaves (Xvfb and xvfb-run's default), and a connection attempted
 * during the reset fails, which VTK answers by aborting the process.
 */
class XConnection {
public:
  /** \brief Connects to display \a name (e.g. ":0"); libX11 is loaded at run
   * time, so a machine without it just gives ok() == false. */
  explicit XConnection (const std::string& name);
  ~XConnection();
  XConnection (const XConnection&) = delete;
  XConnection&
  operator= (const XConnection&) = delete;

  /** \brief True when the server accepted the connection. */
  bool
  ok () const
  {
    return display_ != nullptr;
  }

private:
  void* display_ = nullptr;
};

/** \brief Makes sure this process has a usable X display, starting a private
 * Xvfb when needed, and stops that Xvfb when destroyed (RAII).
 *
 * ensure():
 *  - `DISPLAY` set and the X server opens: nothing to do.
 *  - otherwise (unset, or set but unreachable) and an `Xvfb` binary is on
 *    `PATH`: starts `Xvfb :N -displayfd FD -screen 0 WxHx24 -nolisten tcp -noreset` on
 *    the first N from 90 without a lock file or socket (trying the next one
 *    if another process wins the race), waits until it accepts connections
 *    and sets `DISPLAY` for this process. The server is told to die with
 *    the thread that called ensure() (PR_SET_PDEATHSIG), even when the
 *    process is killed: call it from the main thread, or from a thread that
 *    outlives the rendering.
 *  - otherwise: fails; the error contains kHelp.
 * A DISPLAY that is set but cannot be opened falls back to a private Xvfb
 * with a warning (a stale DISPLAY from an ssh session is common).
 *
 * \code
 * pcl::live_cluster::HeadlessDisplay display;
 * std::string error;
 * if (!display.ensure (&error)) { std::fprintf (stderr, "%s\n", error.c_str ()); return
 * 1; }
 * // ... create VTK windows ...
 * \endcode
 */
class HeadlessDisplay {
public:
  /** The one-line advice given when no display can be had. */
  static constexpr const char* kHelp =
      "no X display: install xvfb (apt-get install xvfb xauth) or set DISPLAY";

  /** \param[in] screen_width, screen_height size of the Xvfb screen, pixels;
   * off-screen framebuffers may be larger. */
  explicit HeadlessDisplay (int screen_width = 1280, int screen_height = 1024);
  ~HeadlessDisplay();
  HeadlessDisplay (const HeadlessDisplay&) = delete;
  HeadlessDisplay&
  operator= (const HeadlessDisplay&) = delete;

  /** \brief Secures a display (see the class comment).
   * \param[out] error on failure, a one-line message containing kHelp.
   * \param[in] timeout_s how long to wait for Xvfb to come up, seconds.
   * \return true when `DISPLAY` names a server that accepts connections; a
   * connection to it is then held until stop() or destruction. */
  bool
  ensure (std::string* error = nullptr, double timeout_s = 10.0);

  /** \brief The display in use after a successful ensure() (e.g. ":0"). */
  const std::string&
  display () const
  {
    return display_;
  }

  /** \brief True when ensure() started a private Xvfb. */
  bool
  startedXvfb () const
  {
    return pid_ > 0;
  }

  /** \brief Whether an X server named \a name accepts a connection (see
   * XConnection; closing the probe may make an idle server reset). */
  static bool
  canOpen (const std::string& name);

  /** \brief Full path of the first executable `Xvfb` on `PATH`, or "". */
  static std::string
  findXvfb ();

  /** \brief Stops the private Xvfb, if any, and restores the previous `DISPLAY`. */
  void
  stop ();

private:
  /** Starts Xvfb on :display_number; on success \a number is the display it reports. */
  bool
  startXvfb (const std::string& xvfb,
             int display_number,
             double timeout_s,
             std::string& number,
             std::string& why);

  int screen_width_;
  int screen_height_;
  pid_t pid_ = -1;
  std::string display_;
  bool had_display_ = false;
  std::unique_ptr<XConnection> held_; ///< keeps the server from resetting while in use
  bool set_env_ = false; ///< DISPLAY was set by ensure() and is restored by stop()
  std::string previous_display_;
};

} // namespace live_cluster
} // namespace pcl
