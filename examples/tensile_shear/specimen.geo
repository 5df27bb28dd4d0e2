// The seed's rock tensile & shear test: a 0.2 m x 0.2 m plate, about 11,100 triangles, with two
// initial horizontal cracks of 2.5 cm at mid-height, from the left and from the right edge. The
// crack lines are lines of the mesh (embedded), so that [[crack]] can cut the mesh along them.
// Physical groups: "rock" (elements), "top", "bottom", "left_upper", "left_lower",
// "right_upper", "right_lower" (edges; the mid-height points belong to the upper and lower edges).
L = 0.2;
a = 0.025;     // crack length
h = 0.00295;   // element size: 11,218 triangles (the seed's "11100")
Mesh.MeshSizeMax = h;
Mesh.MeshSizeMin = h;
Mesh.Algorithm = 6;   // Frontal-Delaunay
Point(1) = {0, 0, 0, h};
Point(2) = {L, 0, 0, h};
Point(3) = {L, L / 2, 0, h};
Point(4) = {L, L, 0, h};
Point(5) = {0, L, 0, h};
Point(6) = {0, L / 2, 0, h};
Point(7) = {a, L / 2, 0, h};       // left crack tip
Point(8) = {L - a, L / 2, 0, h};   // right crack tip
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {6, 7};
Line(8) = {8, 3};
Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Plane Surface(1) = {1};
Line{7, 8} In Surface{1};
Physical Surface("rock") = {1};
Physical Curve("bottom") = {1};
Physical Curve("right_lower") = {2};
Physical Curve("right_upper") = {3};
Physical Curve("top") = {4};
Physical Curve("left_upper") = {5};
Physical Curve("left_lower") = {6};
