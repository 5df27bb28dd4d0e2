// Rock sample for uniaxial compression, 0.1 m x 0.2 m, about 7,580 triangles (the seed's mesh size).
// Physical groups: "rock" (elements), "top" and "bottom" (platen contacts), "left", "right",
// and "anchor" (the middle of the bottom edge, which holds the sample against drifting sideways).
W = 0.1;
H = 0.2;
h = 0.00249;   // element size; scale it to refine (benchmarks/ucs_accuracy does)
Mesh.MeshSizeMax = h;
Mesh.MeshSizeMin = h;
Mesh.Algorithm = 6;   // Frontal-Delaunay: well-shaped triangles
Point(1) = {0, 0, 0, h};
Point(2) = {W / 2, 0, 0, h};
Point(3) = {W, 0, 0, h};
Point(4) = {W, H, 0, h};
Point(5) = {0, H, 0, h};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 1};
Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Physical Surface("rock") = {1};
Physical Curve("bottom") = {1, 2};
Physical Curve("right") = {3};
Physical Curve("top") = {4};
Physical Curve("left") = {5};
Physical Point("anchor") = {2};
