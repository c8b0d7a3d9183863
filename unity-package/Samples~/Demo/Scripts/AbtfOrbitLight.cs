// Turns this object (a light) around the world's up axis at a fixed elevation, like the orbiting light
// of the seed paper's figure 1.

using UnityEngine;

namespace Abtf.Samples
{
    [AddComponentMenu("ABTF Samples/Orbit Light")]
    public sealed class AbtfOrbitLight : MonoBehaviour
    {
        [Tooltip("Elevation above the horizon, degrees.")]
        [Range(1f, 90f)] public float elevationDeg = 35f;

        [Tooltip("Turn rate, degrees per second.")]
        public float degreesPerSecond = 30f;

        private float _azimuth;

        private void Update()
        {
            _azimuth = Mathf.Repeat(_azimuth + degreesPerSecond * Time.deltaTime, 360f);
            transform.rotation = Quaternion.Euler(elevationDeg, _azimuth, 0f);
        }
    }
}
