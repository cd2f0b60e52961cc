/*--------------------------------*- C++ -*----------------------------------*\
| Written by teevtol 0.1.0 (edit freely; `teevtol cases` rewrites it)        |
\*---------------------------------------------------------------------------*/
FoamFile
{
    version     2.0;
    format      ascii;
    class       volScalarField;
    location    "0";
    object      nut;
}

dimensions      [0 2 -1 0 0 0 0];

internalField   uniform 0;

boundaryField
{
    xmin        { type calculated; value uniform 0; } // side
    xmax        { type calculated; value uniform 0; } // side
    ymin        { type calculated; value uniform 0; } // inlet
    ymax        { type calculated; value uniform 0; } // outlet
    top         { type calculated; value uniform 0; }
    ground      { type nutkWallFunction; value uniform 0; }
    "buildings.*" { type nutkWallFunction; value uniform 0; }
}
