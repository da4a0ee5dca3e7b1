// The quarter plate of configs/fem/hole_elastic.json drawn in Gmsh: 48 layers graded by
// 1.0954451 toward the hole, 32 elements on the quarter circle (two transfinite patches).
// Regenerate: gmsh -2 quarter_plate_hole.geo -o quarter_plate_hole.msh -format msh41
r = 0.05; a = 0.5;
Point(1) = {0, 0, 0};
Point(2) = {r, 0, 0}; Point(3) = {a, 0, 0}; Point(4) = {a, a, 0};
Point(5) = {0, a, 0}; Point(6) = {0, r, 0};
Point(7) = {r*Cos(Pi/4), r*Sin(Pi/4), 0};
Line(1) = {2, 3}; Line(2) = {3, 4}; Line(3) = {4, 5}; Line(4) = {5, 6};
Circle(5) = {6, 1, 7}; Circle(6) = {7, 1, 2};
Line(7) = {7, 4};
Curve Loop(1) = {1, 2, -7, 6}; Plane Surface(1) = {1};
Curve Loop(2) = {7, 3, 4, 5}; Plane Surface(2) = {2};
Transfinite Curve{1, 7} = 49 Using Progression 1.0954451;
Transfinite Curve{4} = 49 Using Progression 0.9128709;
Transfinite Curve{2, 6, 3, 5} = 17;
Transfinite Surface{1}; Transfinite Surface{2};
Recombine Surface{1, 2};
Physical Curve("bottom") = {1}; Physical Curve("right") = {2}; Physical Curve("top") = {3};
Physical Curve("left") = {4}; Physical Curve("hole") = {5, 6};
Physical Surface("plate") = {1, 2};
Mesh.MshFileVersion = 4.1;
