// uavdaa's driver of DAIDALUS (benchmarks/daidalus_compare.py builds it against DAIDALUS's library).
// Reads encounters from stdin, in local East-North-Up metres and m/s:
//   case N            then "own x y z vx vy vz" and N lines "intr x y z vx vy vz"
//   time REPS         then a case as above: prints the mean seconds per decision over REPS decisions
// For each case prints "alerts a_1 ... a_N" (DAIDALUS's alert level of each intruder) and
// "bands K" with K lines "low high region" (horizontal direction bands, track degrees clockwise from
// north, region as BandsRegion's integer). The configuration file is argv[1].
#include "Daidalus.h"
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

using namespace larcfm;

static void set_case(Daidalus& daa, const std::vector<double>& own, const std::vector<std::vector<double> >& intr) {
  daa.setOwnshipState("own", Position::makeXYZ(own[0], "m", own[1], "m", own[2], "m"),
                      Velocity::makeVxyz(own[3], own[4], "m/s", own[5], "m/s"), 0.0);
  for (size_t i = 0; i < intr.size(); ++i) {
    const std::vector<double>& q = intr[i];
    daa.addTrafficState("i" + std::to_string(i), Position::makeXYZ(q[0], "m", q[1], "m", q[2], "m"),
                        Velocity::makeVxyz(q[3], q[4], "m/s", q[5], "m/s"), 0.0);
  }
}

static bool read_state(std::istream& in, const char* tag, std::vector<double>& s) {
  std::string t;
  if (!(in >> t) || t != tag) return false;
  s.assign(6, 0.0);
  for (int k = 0; k < 6; ++k) in >> s[k];
  return bool(in);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: daa_cylinder CONFIG < cases" << std::endl;
    return 2;
  }
  Daidalus daa;
  if (!daa.loadFromFile(argv[1])) {
    std::cerr << "daa_cylinder: cannot load " << argv[1] << std::endl;
    return 2;
  }
  std::cout.precision(10);
  std::string word;
  while (std::cin >> word) {
    long reps = 0;
    if (word == "time") {
      std::cin >> reps;
      std::cin >> word;
    }
    if (word != "case") {
      std::cerr << "daa_cylinder: expected 'case', got " << word << std::endl;
      return 2;
    }
    int n = 0;
    std::cin >> n;
    std::vector<double> own;
    std::vector<std::vector<double> > intr(n);
    if (!read_state(std::cin, "own", own)) return 2;
    for (int i = 0; i < n; ++i)
      if (!read_state(std::cin, "intr", intr[i])) return 2;
    if (reps > 0) {
      double acc = 0.0;
      auto t0 = std::chrono::steady_clock::now();
      for (long r = 0; r < reps; ++r) {
        set_case(daa, own, intr);
        for (int i = 1; i <= n; ++i) acc += daa.alertLevel(i);
        acc += daa.horizontalDirectionBandsLength();
      }
      auto t1 = std::chrono::steady_clock::now();
      std::cout << "seconds " << std::chrono::duration<double>(t1 - t0).count() / reps << " " << acc << std::endl;
      continue;
    }
    set_case(daa, own, intr);
    std::cout << "alerts";
    for (int i = 1; i <= n; ++i) std::cout << " " << daa.alertLevel(i);
    std::cout << std::endl;
    int k = daa.horizontalDirectionBandsLength();
    std::cout << "bands " << k << std::endl;
    for (int i = 0; i < k; ++i) {
      Interval iv = daa.horizontalDirectionIntervalAt(i, "deg");
      std::cout << iv.low << " " << iv.up << " " << static_cast<int>(daa.horizontalDirectionRegionAt(i)) << std::endl;
    }
  }
  return 0;
}
