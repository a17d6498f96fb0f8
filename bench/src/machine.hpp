#pragma once
// What the machine is and how loaded it is (/proc), recorded with every run.

#include <string>

namespace bench {

std::string cpuModel();
int cpuCount();
/// "1-min 5-min 15-min" from /proc/loadavg.
std::string loadAverage();

}  // namespace bench
