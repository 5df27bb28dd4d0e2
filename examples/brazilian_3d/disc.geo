// The Brazilian disc: diameter 50 mm, thickness 25 mm (ISRM: t ≈ D/2), Tet4 of about h.
// The rim is split into the two loaded arcs of half-angle alpha (where the curved jaws touch)
// and the two free sides. Groups: rock (the volume), top_arc and bottom_arc (the loaded rim
// faces), bottom_line (the bottom arc's edge on the face z = 0, which holds the disc in z),
// anchor (the node at the bottom of that edge, which holds it in x).
R = 0.025;
t = 0.025;
alpha = 10 * Pi / 180;
h = 0.0025;
h_centre = h;  // the mesh size at the centre (tests/cli_3d.py refines it there)
Point(1) = {0, 0, 0, h_centre};
Point(7) = {0, 0, t, h_centre};
Point(2) = {R * Sin(alpha), R * Cos(alpha), 0, h};
Point(3) = {-R * Sin(alpha), R * Cos(alpha), 0, h};
Point(4) = {-R * Sin(alpha), -R * Cos(alpha), 0, h};
Point(5) = {R * Sin(alpha), -R * Cos(alpha), 0, h};
Point(6) = {0, -R, 0, h};
Circle(1) = {2, 1, 3};  // top arc
Circle(2) = {3, 1, 4};  // left side
Circle(3) = {4, 1, 6};  // bottom arc, left half
Circle(5) = {6, 1, 5};  // bottom arc, right half
Circle(4) = {5, 1, 2};  // right side
Curve Loop(1) = {1, 2, 3, 5, 4};
Plane Surface(1) = {1};
Point{1} In Surface{1};
out[] = Extrude {0, 0, t} { Surface{1}; };
Point{7} In Surface{out[0]};
Line(20) = {1, 7};  // the disc's axis, in the mesh: the size h_centre holds along it
Line{20} In Volume{out[1]};
// out[0]: the face z = t, out[1]: the volume, out[2..6]: the rim faces of curves 1, 2, 3, 5, 4
Physical Volume("rock") = {out[1]};
Physical Surface("top_arc") = {out[2]};
Physical Surface("bottom_arc") = {out[4], out[5]};
Physical Curve("bottom_line") = {3, 5};
Physical Point("anchor") = {6};
Mesh.CharacteristicLengthMax = h;
