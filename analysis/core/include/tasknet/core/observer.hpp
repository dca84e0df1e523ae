#pragma once
// What long work — a launch, an experiment, an identification, the monitor — tells its user while
// it runs goes to an observer, never straight to a terminal: the command line shows it on stderr
// (a progress line rewritten in place on a terminal), a quiet run drops the progress, a test can
// collect it.
//
//   class Collected : public tasknet::RunObserver {
//    public:
//     void message(const std::string& text) override { lines.push_back(text); }
//     std::vector<std::string> lines;
//   };
//   Collected seen;
//   options.observer = &seen;
//   tasknet::runtime::launch_point(options, interrupted);

#include <string>

namespace tasknet {

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // True when a progress line replaces the one before (a terminal): progress may be shown often.
  // Otherwise every line stays, and the runs show it every few seconds.
  virtual bool live() const { return false; }
  // The state of the work now ("pass: episode 3/20 · 1.2 s"), replacing the last progress line.
  virtual void progress(const std::string& line) { (void)line; }
  // The progress line is finished: what follows starts on a line of its own.
  virtual void end_progress() {}
  // Something that happened and stays said ("R2 exited (status 9); restarting it").
  virtual void message(const std::string& text) { (void)text; }
  // A warning line as tasknet::WarningPolicy formats it ("PLACE: warning: ...").
  virtual void warning(const std::string& line) { (void)line; }
};

}  // namespace tasknet
