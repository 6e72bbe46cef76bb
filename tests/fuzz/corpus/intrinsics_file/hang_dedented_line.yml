%YAML:1.0
%rows: 3
   cols: 3
   dt: d
   data: [ 5. ]
di---s
imat