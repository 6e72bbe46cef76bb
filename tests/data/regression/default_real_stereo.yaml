# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_gjm3jO/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08364888015326218, -0.0006902133611085197, -0.00122070182891637], quaternion_wxyz: [0.9999959640028863, -0.0010790242608563763, -0.0015818364675287012, 0.0020989230506792515]},
      sigma_rotation_deg: [0.11545672183252476, 0.10538370731945877, 0.022219072762734028], sigma_translation_mm: [0.1692401785007021, 0.13943131821981838, 0.6140497983476205],
      covariance: [4.060627766321126e-06, 1.1758313190421781e-07, 2.5050802776004534e-07, 5.640605425374156e-08, -2.099908385173311e-08, -2.916839499534564e-07, 1.1758313190421615e-07, 3.3829975284267432e-06, 3.795899048014863e-09, 3.534635506904773e-08, 8.340356165147175e-09, -9.031033673765981e-08, 2.5050802776004497e-07, 3.795899048014957e-09, 1.5038571935073265e-07, 6.516088761316573e-09, 4.576030987182741e-09, -2.8911484719787845e-08, 5.6406054253742675e-08, 3.534635506904755e-08, 6.516088761316517e-09, 2.8642238018949516e-08, -2.2473127348301336e-09, -4.0999229412183086e-08, -2.09990838517333e-08, 8.34035616514727e-09, 4.576030987182738e-09, -2.2473127348303184e-09, 1.9441092500516257e-08, 9.49006436314469e-09, -2.9168394995345544e-07, -9.031033673765976e-08, -2.891148471978772e-08, -4.099922941218342e-08, 9.4900643631445e-09, 3.770571548507534e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 3.839807e-14 <= 1.000000e-12"
  initial_cost: 715.095140893508
  final_cost: 1338.2560833002203
  iterations: 206
  rounds: 51
  seconds: 0.25330126
  residuals: 2828
  sigma0: 1.0019695844870864
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.1321203558483, fy_px: 534.1867268700681, cx_px: 342.8440752552148, cy_px: 233.71872813986448, distortion: [-0.27588115545931796, 0.004848517870712398, 0.0012515759213968455, 1.5215763037467137e-05, 0.18014028230013268], sigma: {source: declared, fx_px: 0.626648459791447, fy_px: 0.6361849278125109, cx_px: 0.5807935226399262, cy_px: 0.6451001215919787, distortion: [0.0067864373862945365, 0.05204184884117982, 0.0001437071394361704, 0.0001759392016960798, 0.11143519325928333]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.3217904897841, cx_px: 329.09844088401417, cy_px: 246.1286872761739, distortion: [-0.2937791230844212, 0.14579561490602547, -0.0006669542115489972, 0.0006708939828047053, -0.07008823766269626], sigma: {source: declared, fx_px: 0.9273639003431661, fy_px: 0.8814863691492193, cx_px: 0.878599927397331, cy_px: 0.9151326734312867, distortion: [0.005427719007784464, 0.02476704618712934, 0.000171635804597248, 0.00040049273030511934, 0.03572131963730693]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.999999900561709, -0.0004448383383965658, 3.144252969685409e-05, 2.6055600301266523e-06, 2.7823249313102215e-06, 3.1807302058979e-05, 0.0001523342739171529]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.9999995507438146, 0.0007422890554233326, -0.00046367603855737875, 0.00036403799040824185, 4.071264152331006e-05, 6.461833956767156e-05, 4.397816167431597e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992197896446, 0.000983858208076805, 0.0007662234410741638, 7.310791786290096e-05, 2.568353168827342e-05, 3.159210707218837e-05, -0.0002809521725371427]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999994979165088, -0.0008679831446905926, 0.0004958557721197719, -6.999318233361537e-05, 8.28415243190183e-05, 1.6427349451390907e-05, -0.00010163430012810748]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994640976737, 0.0005645522481352504, 0.0008619613582901341, -0.00010053725724828205, 0.00016711517914438212, -9.784241150760232e-05, -0.00018312817666162436]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.9999994525447662, 0.00030026951880236585, 0.0009763642813767772, 0.00022685056186842644, -1.1236721849275678e-05, 0.0002298672059977025, 0.00012001327168828804]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.999999457035134, 0.000977014806049113, 0.00035084250440885266, 9.100023973176901e-05, 9.544373134334085e-06, 5.060719507251229e-05, 0.00021934557778768772]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.9999989283700175, 0.0002096925693038212, -0.0011963780739939268, -0.0008172926945280122, 6.782475124808466e-05, 0.0001267754941246715, -2.098901858428854e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995441945161, 0.0006647339574532783, -0.0006710602867139033, -0.00013934709294038396, 1.6713015212162538e-05, 4.0871035244658265e-06, 3.306660665604103e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.9999995565277323, -5.628037778821802e-05, -0.0009314054300943859, 0.00012751777865084398, 1.056155042882957e-05, 1.5720941960822665e-05, 6.853792266997482e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996919484098, 0.00038120539021702224, 0.0006856631526448863, -2.552602282899393e-05, 8.214449202375649e-05, -0.00010037304797210636, -0.000122976081377744]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.9999999883632167, -5.392232879444562e-05, 0.00010043403189578265, 0.0001013851751307307, 2.6759024005741282e-05, 3.700136364798329e-05, 0.00010709673931396261]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.9999992730152116, -0.0005952741584381266, -0.001014798537121044, 0.00026420002680928404, 9.185593535543103e-06, -1.0745501604313205e-05, 1.6824642808623072e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321865036174, max_radius: 0.6616250240921839}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470085, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.16298657125310728}
  per_camera:
    left: {points: 687, rms_px: 0.12655367634937034}
    right: {points: 688, rms_px: 0.19260861683060343}
  per_target:
    chess: {points: 1375, rms_px: 0.16298657125310728}
  per_snapshot:
    1: {points: 106, rms_px: 0.1508661496590999}
    2: {points: 96, rms_px: 0.18915637396740773}
    3: {points: 108, rms_px: 0.16573296728536613}
    4: {points: 108, rms_px: 0.1514270966203983}
    5: {points: 105, rms_px: 0.14807959810731178}
    6: {points: 108, rms_px: 0.18487972230369118}
    7: {points: 105, rms_px: 0.14990355035171132}
    8: {points: 107, rms_px: 0.24169327024940537}
    9: {points: 105, rms_px: 0.14590508169292543}
    11: {points: 108, rms_px: 0.12687093596218385}
    12: {points: 108, rms_px: 0.1561770109134467}
    13: {points: 103, rms_px: 0.15051942988183145}
    14: {points: 108, rms_px: 0.12511391263420668}
noise:
  mode: estimated
  variance_iterations: 48
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.12997877107072398, used: 0.12997877107072398, agrees_with_declared: false, sigma_of_estimate: 0.002552125476819, redundancy: 1302.452872729893, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.1331137909515397, used: 0.1331137909515397, agrees_with_declared: false, sigma_of_estimate: 0.002611548721219913, redundancy: 1304.8216747974272, residuals: 1376, estimable: true, oblique_px: 0.04869263518333144, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.04663536898253358, estimated: 0.07617857905333049, used: 0.07617857905333049, agrees_with_declared: false, sigma_of_estimate: 0.01105234780314162, redundancy: 29.306409689847403, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.10083327019970459, estimated: 0.13129109903187622, used: 0.10083327019970459, agrees_with_declared: true, sigma_of_estimate: 0.017526625325895655, redundancy: 31.348525571135102, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.7950044591346523}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.756543337284297}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273912973526114}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6642649973468897}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.223588686805222}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.298521545545209}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7241056577635745}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.308920180107775}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.294369570422624}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4978823820812983}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.256426876653123}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.5178815723146086}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.129091809679454}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.320393681092597}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.9616956786960165}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.3369870781561746}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.5022648630161646}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.1100187004701552}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0304476336453992}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.5040605831731557}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.4681982850438122}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7483599627418214}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.3339976438657413}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.4683697629094548}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.048590309338926}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.880114214583367}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.781912046433207}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.1630654404824954}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.809058758564458}
drop_influence:
  all_shift_sigmas: 0.20306524892340388
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.04026839681881978, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.049375661365645494, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.11568250085923475, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.04228993055965407, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.09210840525196841, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.05300523891727831, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.061930681740944064, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.04529856369876669, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.03187189670902319, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.01402020121961149, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.2052710402010431, threshold_ratio: 1.569369979935993, shared_rms_px: 0.01984290260882979, rotation_rms_deg: 0.0044233449148618, translation_rms_mm: 0.008112633399504594, temporal_correlation: 0.12147861147088107, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.084443876604429, threshold_ratio: 1.569369979935993, shared_rms_px: 0.10710849706751478, rotation_rms_deg: 0.04663536898253358, translation_rms_mm: 0.10083327019970459, temporal_correlation: -0.04815596248788858, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.0039430482372245
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.003602573
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.75344763865855, factor: 1.091939449471253}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9260217447100484, rotation_share: 0.9488343175225631}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.133 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera right: its views of the moving board are shifted as a whole, by 0.11 px on average, 5x the shift its pixel noise allows", advice: "check that the cameras were triggered together (a time offset, or a rolling shutter with a moving board, shifts whole views); hold the board still for each snapshot"}
    - {severity: "note", finding: "camera right: its views' shared errors are systematic, not random: they grow with where the target is in its view (F = 9 over 13 views; along the depth +0.33 % of the distance, about a focal length off by as much): its intrinsics or lens model do not fit; within 3 sigmas of its declared focal length (0.17 %), whose uncertainty the sigmas carry", advice: ""}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
