// The seed's U-shaped groove: 1 m wide, 0.3 m tall (0.05 m thick in the scene), walls and floor
// 0.1 m thick, open at the top. 470 triangles (gmsh 4.8), about the seed's 461.
lc = 0.0277;
Point(1) = {0.0, 0.0, 0, lc};
Point(2) = {1.0, 0.0, 0, lc};
Point(3) = {1.0, 0.3, 0, lc};
Point(4) = {0.9, 0.3, 0, lc};
Point(5) = {0.9, 0.1, 0, lc};
Point(6) = {0.1, 0.1, 0, lc};
Point(7) = {0.1, 0.3, 0, lc};
Point(8) = {0.0, 0.3, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 7};
Line(7) = {7, 8};
Line(8) = {8, 1};
Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7, 8};
Plane Surface(1) = {1};
Physical Surface("groove") = {1};
Physical Curve("top") = {3, 7};
Physical Curve("floor") = {5};
Physical Curve("bottom") = {1};
