// The ISRM uniaxial compression specimen: a cylinder of diameter 50 mm and height 100 mm,
// Tet4 of about h. Groups: rock (the volume), top and bottom (the end faces), anchor (the node
// at the bottom's centre) and anchor_y (the node on the bottom's rim at +x): frictionless
// platens hold the sample with these two against drifting and spinning.
SetFactory("OpenCASCADE");
h = 0.005;
Cylinder(1) = {0, 0, 0, 0, 0, 0.1, 0.025};
e = 1e-6;
bottom() = Surface In BoundingBox{-1, -1, -e, 1, 1, e};
top() = Surface In BoundingBox{-1, -1, 0.1 - e, 1, 1, 0.1 + e};
Point(100) = {0, 0, 0, h};
Point{100} In Surface{bottom(0)};
Physical Volume("rock") = {1};
Physical Surface("bottom") = {bottom()};
Physical Surface("top") = {top()};
Physical Point("anchor") = {100};
Physical Point("anchor_y") = Point In BoundingBox{0.025 - e, -e, -e, 0.025 + e, e, e};
Mesh.CharacteristicLengthMax = h;
