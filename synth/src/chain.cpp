// The generated networks of isd/synth/chain.h.
#include "isd/synth/chain.h"

#include <sstream>

namespace isd::synth {

std::string chain_network_text(size_t masses, ChainInerter inerter) {
  std::ostringstream o;
  o << "network chain" << masses << "\n";
  o << "param k0 = 200000\n";
  // Distinct defaults per link, so that no two links are alike (a test comparing against a matrix
  // assembled by hand then sees every index).
  for (size_t i = 1; i <= masses; ++i) {
    o << "param m" << i << " = " << 100 + 7 * i << "\n";
    if (i == 1) continue;
    o << "param k" << i << " = " << 10000 + 300 * i << " [0, 100000]\n";
    o << "param c" << i << " = " << 500 + 11 * i << " [0, 5000]\n";
    o << "param b" << i << " = " << 20 + i << " [0, 500]\n";
    if (inerter == ChainInerter::Series) o << "param cb" << i << " = " << 900 + 13 * i << " [0, 5000]\n";
  }
  for (size_t i = 1; i <= masses; ++i) o << "mass M" << i << " n" << i << " m" << i << "\n";
  o << "spring tyre n1 road k = k0\n";
  for (size_t i = 2; i <= masses; ++i) {
    const std::string a = "n" + std::to_string(i - 1), b = "n" + std::to_string(i), n = std::to_string(i);
    o << "spring k" << n << " " << b << " " << a << " k = k" << n << "\n";
    o << "damper c" << n << " " << b << " " << a << " c = c" << n << "\n";
    if (inerter == ChainInerter::Parallel) {
      o << "inerter b" << n << " " << b << " " << a << " b = b" << n << "\n";
    } else {
      o << "inerter b" << n << " " << b << " mid" << n << " b = b" << n << "\n";
      o << "damper cb" << n << " mid" << n << " " << a << " c = cb" << n << "\n";
    }
  }
  o << "road road\n";
  o << "output top = acc(n" << masses << ")\n";
  o << "output defl = disp(n" << masses << ") - disp(n1)\n";
  o << "output tyre = force(tyre)\n";
  return o.str();
}

std::string shear_building_network_text(size_t storeys) {
  std::ostringstream o;
  o << "network shear" << storeys << "\n";
  for (size_t i = 1; i <= storeys; ++i) {
    o << "param m" << i << " = " << 2000 - 20 * i << " [100, 10000]\n";
    o << "param k" << i << " = " << 400000 - 5000 * i << " [0, 1000000]\n";
    o << "param c" << i << " = " << 2000 + 13 * i << " [0, 20000]\n";
    o << "param b" << i << " = " << 100 + 3 * i << " [0, 5000]\n";
  }
  for (size_t i = 1; i <= storeys; ++i) o << "mass M" << i << " f" << i << " m" << i << "\n";
  for (size_t i = 1; i <= storeys; ++i) {
    const std::string n = std::to_string(i), below = i == 1 ? "base" : "f" + std::to_string(i - 1);
    o << "spring k" << n << " f" << n << " " << below << " k = k" << n << "\n";
    o << "damper c" << n << " f" << n << " " << below << " c = c" << n << "\n";
    o << "inerter b" << n << " f" << n << " " << below << " b = b" << n << "\n";
  }
  o << "road base\n";
  o << "output top = acc(f" << storeys << ")\n";
  o << "output drift = disp(f" << storeys << ")";
  if (storeys > 1) o << " - disp(f" << storeys - 1 << ")";
  o << "\n";
  o << "output base_shear = force(k1) + force(c1) + force(b1)\n";
  return o.str();
}

std::string many_parameters_network_text(size_t params) {
  std::ostringstream o;
  o << "network many_parameters\n";
  o << "param m1 = 320\nparam m2 = 45\nparam kt = 190000\nparam c = 1300\nparam b = 200\n";
  for (size_t i = 1; i <= params; ++i) o << "param p" << i << " = " << 1 + i % 7 << " [0, 100]\n";
  o << "mass body sprung m1\nmass wheel unsprung m2\n";
  o << "spring suspension sprung unsprung k = ";
  for (size_t i = 1; i <= params; ++i) o << (i > 1 ? " + p" : "p") << i;
  o << "\n";
  o << "damper damper sprung unsprung c = c\ninerter inerter sprung unsprung b = b\n";
  o << "spring tyre unsprung road k = kt\nroad road\n";
  o << "output BA = acc(sprung)\noutput SWS = disp(sprung) - disp(unsprung)\noutput DTL = force(tyre)\n";
  return o.str();
}

}  // namespace isd::synth
