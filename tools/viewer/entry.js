// The parts of three.js that viewer.html uses, bundled by build.sh into one script that
// defines window.THREE_VIEWER (three 0.188.0, MIT licence: LICENSE-three.txt beside the bundle).
export {
  AmbientLight, AnimationMixer, Box3, BufferAttribute, Color, DirectionalLight, DoubleSide,
  LoopRepeat, MeshStandardMaterial, PerspectiveCamera, Scene, Vector3, WebGLRenderer,
} from "three";
export { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
export { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
