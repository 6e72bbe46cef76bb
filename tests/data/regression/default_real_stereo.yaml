# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_fhTJn9/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08364888015326222, -0.000690213361108521, -0.0012207018289163685], quaternion_wxyz: [0.9999959640028863, -0.0010790242608563782, -0.0015818364675288016, 0.002098923050679322]},
      sigma_rotation_deg: [0.11545672183233541, 0.10538370732009512, 0.022219072762585702], sigma_translation_mm: [0.16924017849834447, 0.1394313182202619, 0.6140497983479701],
      covariance: [4.060627766307808e-06, 1.1758313198188605e-07, 2.505080277515932e-07, 5.640605424508778e-08, -2.0999083852093488e-08, -2.91683949956208e-07, 1.175831319818843e-07, 3.382997528467599e-06, 3.795899044467331e-09, 3.5346355063845156e-08, 8.340356180469536e-09, -9.031033674422884e-08, 2.505080277515928e-07, 3.795899044466778e-09, 1.5038571934872483e-07, 6.516088760149716e-09, 4.576030987449038e-09, -2.8911484719273074e-08, 5.640605424508817e-08, 3.5346355063842284e-08, 6.516088760149569e-09, 2.8642238018151495e-08, -2.2473127343194955e-09, -4.099922941166834e-08, -2.0999083852093137e-08, 8.34035618047002e-09, 4.576030987449054e-09, -2.247312734319629e-09, 1.9441092500639937e-08, 9.49006436261182e-09, -2.9168394995620793e-07, -9.031033674422616e-08, -2.891148471927304e-08, -4.099922941166866e-08, 9.490064362611852e-09, 3.770571548511829e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 2.990292e-14 <= 1.000000e-12"
  initial_cost: 715.0951405070728
  final_cost: 1338.2560833002053
  iterations: 206
  rounds: 51
  seconds: 0.189929128
  residuals: 2828
  sigma0: 1.0019695844870808
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.1321203558483, fy_px: 534.1867268700681, cx_px: 342.8440752552148, cy_px: 233.71872813986448, distortion: [-0.27588115545931796, 0.004848517870712384, 0.0012515759213968455, 1.5215763037467159e-05, 0.1801402823001327], sigma: {source: declared, fx_px: 0.6266484597915658, fy_px: 0.6361849278126578, cx_px: 0.5807935226420154, cy_px: 0.6451001215912655, distortion: [0.006786437386294437, 0.05204184884117887, 0.00014370713943617186, 0.0001759392016960893, 0.11143519325928163]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.3217904897841, cx_px: 329.09844088401417, cy_px: 246.1286872761739, distortion: [-0.2937791230844212, 0.14579561490602547, -0.0006669542115489972, 0.0006708939828047053, -0.07008823766269627], sigma: {source: declared, fx_px: 0.9273639003430566, fy_px: 0.8814863691490007, cx_px: 0.8785999273949024, cy_px: 0.9151326734311839, distortion: [0.005427719007783847, 0.024767046187127037, 0.00017163580459724688, 0.0004004927303051156, 0.035721319637304134]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.999999900561709, -0.00044483833839666494, 3.144252969675643e-05, 2.60556003020464e-06, 2.7823249312403942e-06, 3.180730205898182e-05, 0.0001523342739171712]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.9999995507438146, 0.0007422890554231304, -0.00046367603855758247, 0.0003640379904085354, 4.071264152329602e-05, 6.461833956776443e-05, 4.3978161674377273e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992197896446, 0.0009838582080769346, 0.000766223441074061, 7.310791786303353e-05, 2.5683531688292655e-05, 3.1592107072192196e-05, -0.0002809521725372212]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999994979165088, -0.0008679831446905827, 0.0004958557721196346, -6.999318233354616e-05, 8.284152431903608e-05, 1.6427349451410236e-05, -0.00010163430012814942]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994640976737, 0.0005645522481350845, 0.0008619613582901852, -0.0001005372572481191, 0.00016711517914440896, -9.784241150765521e-05, -0.00018312817666167966]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.9999994525447662, 0.0003002695188024657, 0.0009763642813767992, 0.00022685056186846672, -1.1236721849303952e-05, 0.00022986720599756452, 0.00012001327168848911]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.999999457035134, 0.000977014806049029, 0.0003508425044088378, 9.100023973146556e-05, 9.54437313430263e-06, 5.060719507251015e-05, 0.00021934557778783512]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.9999989283700175, 0.00020969256930378593, -0.0011963780739939552, -0.0008172926945281127, 6.782475124814982e-05, 0.0001267754941248153, -2.0989018584340825e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995441945161, 0.0006647339574532994, -0.0006710602867139727, -0.00013934709294028725, 1.6713015212141175e-05, 4.087103524465615e-06, 3.306660665608846e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.9999995565277323, -5.6280377788210495e-05, -0.0009314054300944045, 0.000127517778650774, 1.056155042881842e-05, 1.5720941960832914e-05, 6.853792267006523e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996919484098, 0.0003812053902168887, 0.000685663152644946, -2.5526022828765736e-05, 8.214449202374424e-05, -0.00010037304797211582, -0.00012297608137781606]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.9999999883632167, -5.392232879447707e-05, 0.00010043403189575025, 0.00010138517513077531, 2.6759024005706486e-05, 3.7001363648028696e-05, 0.00010709673931391252]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.9999992730152116, -0.0005952741584381927, -0.0010147985371210043, 0.00026420002680947274, 9.185593535592265e-06, -1.0745501604200932e-05, 1.6824642808535113e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321865036174, max_radius: 0.6616250240921839}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470085, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.16298657125310548}
  per_camera:
    left: {points: 687, rms_px: 0.1265536763493687}
    right: {points: 688, rms_px: 0.19260861683060151}
  per_target:
    chess: {points: 1375, rms_px: 0.16298657125310548}
  per_snapshot:
    1: {points: 106, rms_px: 0.15086614965909087}
    2: {points: 96, rms_px: 0.18915637396742227}
    3: {points: 108, rms_px: 0.1657329672853622}
    4: {points: 108, rms_px: 0.1514270966203941}
    5: {points: 105, rms_px: 0.14807959810731106}
    6: {points: 108, rms_px: 0.1848797223034326}
    7: {points: 105, rms_px: 0.14990355035174593}
    8: {points: 107, rms_px: 0.24169327024952855}
    9: {points: 105, rms_px: 0.14590508169292193}
    11: {points: 108, rms_px: 0.12687093596224353}
    12: {points: 108, rms_px: 0.15617701091346167}
    13: {points: 103, rms_px: 0.15051942988182884}
    14: {points: 108, rms_px: 0.12511391263421354}
noise:
  mode: estimated
  variance_iterations: 48
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.1299787710707245, used: 0.1299787710707245, agrees_with_declared: false, sigma_of_estimate: 0.00255212547681901, redundancy: 1302.4528727298925, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.13311379095153789, used: 0.13311379095153789, agrees_with_declared: false, sigma_of_estimate: 0.0026115487212198777, redundancy: 1304.8216747974259, residuals: 1376, estimable: true, oblique_px: 0.048692635183335393, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.046635368982538235, estimated: 0.07617857905333121, used: 0.07617857905333121, agrees_with_declared: false, sigma_of_estimate: 0.011052347803141759, redundancy: 29.306409689847253, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.1008332701997189, estimated: 0.13129109903188738, used: 0.1008332701997189, agrees_with_declared: true, sigma_of_estimate: 0.017526625325897528, redundancy: 31.348525571135415, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.7950044591347756}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.7565433372843526}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273912973526114}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6642649973469545}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.223588686805352}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.298521545545442}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7241056577638858}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.3089201801081805}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.2943695704226545}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4978823820812983}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.256426876653235}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.5178815723147276}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.129091809679574}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.320393681092867}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.9616956786960418}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.336987078156213}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.5022648630162085}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.110018700470118}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0304476336452304}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.5040605831731395}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.46819828504344163}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7483599627419341}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.3339976438658525}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.468369762909568}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.0485903093389863}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8801142145833699}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7819120464333074}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.1630654404823995}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.8090587585642393}
drop_influence:
  all_shift_sigmas: 0.20306524892323785
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.040268396818817616, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.049375661365656874, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.11568250085927302, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.04228993055966254, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.09210840525188076, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.0530052389172258, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.06193068174094665, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.04529856369877069, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.03187189670900073, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.014020201219616647, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
model_check:
  intrinsics_refined: false
  intrinsics:
    - camera: left
      model: "intrinsics and the rational terms k4-k6"
      dof: 10
      statistic: 17.022669566495438
      threshold: 33.524937837546645
      rejected: false
      intrinsics_shift: "fx +0.7 px, fy +0.7 px, cx -0.4 px, cy +0.4 px, k3 -0.062"
      frames:
        - {frame: camera/right, translation_mm: [-0.010783455832488943, -0.02652260995299106, 0.267146153329988], rotation_deg: [0.034334774968431986, 0.043334287495239085, -0.00024690507050483337], sigmas: 0.4350561697906485}
    - camera: right
      model: "intrinsics and the rational terms k4-k6"
      dof: 10
      statistic: 24.305397968383886
      threshold: 33.524937837546645
      rejected: false
      intrinsics_shift: "fx -2.7 px, fy -2.5 px, cx -1.6 px, cy +2.4 px, k5 -0.019"
      frames:
        - {frame: camera/right, translation_mm: [-0.41783447292291453, 0.06527132493387379, 1.6593255548747334], rotation_deg: [-0.2439713439069381, -0.098466124771349, -0.026301850588974596], sigmas: 2.702265450357539}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.20527104020080364, threshold_ratio: 1.5693699799359453, shared_rms_px: 0.019842902608818304, rotation_rms_deg: 0.004423344914863188, translation_rms_mm: 0.008112633399488004, temporal_correlation: 0.12147861147179845, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.084443876606317, threshold_ratio: 1.5693699799359453, shared_rms_px: 0.10710849706753933, rotation_rms_deg: 0.046635368982538235, translation_rms_mm: 0.1008332701997189, temporal_correlation: -0.04815596248829323, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.0039430482372134
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.002297617
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.7534476386584, factor: 1.0919394494712538}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.926021744710795, rotation_share: 0.9488343175173637}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera right's intrinsics (/tmp/cellcal_test_fhTJn9/dataset/right.yml) come from a calibration that used 1 image(s) it flagged as outliers itself (/work/main/../shared/datasets/real/opencv_chessboard/right05.jpg)", advice: "calibrate right again without them (cellcal intrinsics leaves flagged images out by default; add images if too few were left), or refine its intrinsics here (--refine_intrinsics)"}
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.133 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera right: its views of the moving board are shifted as a whole, by 0.11 px on average, 5x the shift its pixel noise allows", advice: "check that the cameras were triggered together (a time offset, or a rolling shutter with a moving board, shifts whole views); hold the board still for each snapshot"}
    - {severity: "note", finding: "camera right: its views' shared errors are systematic, not random: they grow with where the target is in its view (F = 9 over 13 views; along the depth +0.33 % of the distance, about a focal length off by as much): its intrinsics or lens model do not fit; within 3 sigmas of its declared focal length (0.17 %), whose uncertainty the sigmas carry", advice: ""}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
