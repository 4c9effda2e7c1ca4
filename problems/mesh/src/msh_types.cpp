#include <dd_opt/mesh/msh.hpp>

namespace dd_opt::mesh {

int msh_element_node_count(int type) {
  // Node counts of the fixed-size gmsh element types (GmshDefines numbering).
  static constexpr short counts[] = {
      -1,                                            // 0: unused
      2,   3,   4,   4,   8,   6,   5,   3,   6,   9,  // 1-10: line, tri, quad, tet, hex, prism, pyr, line3, tri6, quad9
      10,  27,  18,  14,  1,   8,   20,  15,  13,  9,  // 11-20: tet10, hex27, prism18, pyr14, point, quad8, hex20, prism15, pyr13, tri9
      10,  12,  15,  15,  21,  4,   5,   6,   20,  35, // 21-30: tri10, tri12, tri15, tri15i, tri21, line4, line5, line6, tet20, tet35
      56,  22,  28,  -1,  -1,  16,  25,  36,  12,  16, // 31-40: tet56, tet22, tet28, polygon, polyhedron, quad16, quad25, quad36, quad12, quad16i
      20,  28,  36,  45,  55,  66,  49,  64,  81,  100, // 41-50: quad20, tri28..tri66, quad49, quad64, quad81, quad100
      121, 18,  21,  24,  27,  30,  24,  28,  32,  36,  // 51-60: quad121, tri18, tri21i, tri24, tri27, tri30, quad24, quad28, quad32, quad36i
      40,  7,   8,   9,   10,  11,  -1,  -1,  -1,  -1,  // 61-70: quad40, line7..line11, lineB, triB, polygonB, lineC
      84,  120, 165, 220, 286, -1,  -1,  -1,  34,  40,  // 71-80: tet84..tet286, (76-78 unused), tet34, tet40
      46,  52,  58,  1,   1,   1,   1,   1,   1,   40,  // 81-90: tet46, tet52, tet58, line1, tri1, quad1, tet1, hex1, prism1, prism40
      75,  64,  125, 216, 343, 512, 729, 1000, 32, 44,  // 91-100: prism75, hex64..hex1000, hex32, hex44
      56,  68,  80,  92,  104, 126, 196, 288, 405, 550, // 101-110: hex56..hex104, prism126..prism550
      24,  33,  42,  51,  60,  69,  78,  30,  55,  91,  // 111-120: prism24..prism78, pyr30, pyr55, pyr91
      140, 204, 285, 385, 21,  29,  37,  45,  53,  61,  // 121-130: pyr140..pyr385, pyr21..pyr61
      69,  1,   -1,  -1,  -1,  -1,  16,  -1,  -1,  4,   // 131-140: pyr69, pyr1, (sub-elements), tet16, (mini), trih4
  };
  if (type < 0 || type >= static_cast<int>(sizeof counts / sizeof counts[0])) return -1;
  return counts[type];
}

}  // namespace dd_opt::mesh
