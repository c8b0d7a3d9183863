// Edit-mode tests of the importer (Unity Test Framework). They import a fixture the test writes
// nowhere: point ABTF_TEST_FILE at an .abtf file (e.g. target/unity-sample/abtf-panel.abtf) copied
// under Assets/, or they are skipped. The test command only compiles them.

using System.IO;
using Abtf.Editor;
using NUnit.Framework;
using UnityEditor;
using UnityEngine;

namespace Abtf.Tests.Editor
{
    public class AbtfImporterTests
    {
        private const string Fixture = "Assets/AbtfTestFixture.abtf";

        [Test]
        public void ImportsAMaterialWithTextureArrays()
        {
            string source = System.Environment.GetEnvironmentVariable("ABTF_TEST_FILE");
            if (string.IsNullOrEmpty(source) || !File.Exists(source))
            {
                Assert.Ignore("set ABTF_TEST_FILE to an .abtf file");
                return;
            }
            File.Copy(source, Fixture, true);
            try
            {
                AssetDatabase.ImportAsset(Fixture, ImportAssetOptions.ForceSynchronousImport);
                var material = AssetDatabase.LoadAssetAtPath<Material>(Fixture);
                Assert.IsNotNull(material, "the main object is the material");
                var info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(Fixture);
                Assert.IsNotNull(info);
                Assert.Greater(info.layerCount, 1);
                Assert.IsNotNull(material.GetTexture("_AbtfLayers0") as Texture2DArray);
                var importer = (AbtfImporter)AssetImporter.GetAtPath(Fixture);
                Assert.AreEqual(AbtfImportFormat.FileFormat, importer.textureFormat);
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }

        /// <summary>ABTF_TEST_FILE copied under Assets/ and imported, or null (the test is ignored).</summary>
        private static string ImportFixture(string variable)
        {
            string source = System.Environment.GetEnvironmentVariable(variable);
            if (string.IsNullOrEmpty(source) || !File.Exists(source))
            {
                Assert.Ignore("set " + variable + " to an .abtf file");
                return null;
            }
            File.Copy(source, Fixture, true);
            AssetDatabase.ImportAsset(Fixture, ImportAssetOptions.ForceSynchronousImport);
            return Fixture;
        }

        [Test]
        public void TheEnvironmentLightAndTheCostsAreImported()
        {
            if (ImportFixture("ABTF_TEST_FILE") == null)
                return;
            try
            {
                var material = AssetDatabase.LoadAssetAtPath<Material>(Fixture);
                var sh = material.GetTexture("_AbtfSh") as Texture2DArray;
                Assert.IsNotNull(sh, "the SH projection is a sub-asset bound to the material");
                Assert.AreEqual(7, sh.depth);
                Assert.IsTrue(material.IsKeywordEnabled(AbtfKeywords.ShAmbient));
                var info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(Fixture);
                Assert.Greater(info.arrayBytes, 0L);
                Assert.IsFalse(float.IsNaN(info.interpolationPsnrDb), "the interpolation figure is measured");
                Assert.AreEqual(info.materialLayerCount, info.layerCount, "no scene set-up: every layer");
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }

        [Test]
        public void AKeyLightSceneImportsASubsetWithTheRemap()
        {
            if (ImportFixture("ABTF_TEST_FILE") == null)
                return;
            try
            {
                var importer = (AbtfImporter)AssetImporter.GetAtPath(Fixture);
                importer.interpolation = Abtf.Interop.AbtfInterpolation.Nearest;
                importer.scene = AbtfSceneSetup.Default;
                importer.scene.enabled = true;
                importer.scene.lights = new[]
                {
                    new AbtfSceneLightSetup { kind = Abtf.Interop.AbtfSceneLightKind.Key, thetaDeg = 30f, phiDeg = 45f, coneDeg = 2f },
                };
                importer.SaveAndReimport();
                var info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(Fixture);
                Assert.Less(info.layerCount, info.materialLayerCount, "a key light loads a subset");
                var material = AssetDatabase.LoadAssetAtPath<Material>(Fixture);
                Assert.IsTrue(material.IsKeywordEnabled(AbtfKeywords.LayerRemap));
                var remap = material.GetTexture("_AbtfRemap");
                Assert.IsNotNull(remap);
                Assert.AreEqual(info.materialLayerCount, remap.width);
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }

        [Test]
        public void APcaFileImportsItsBasisAndDecodeTables()
        {
            // e.g. `abtf convert abtf-panel.abtf panel-pca.abtf --representation pca8-f16`
            if (ImportFixture("ABTF_TEST_PCA_FILE") == null)
                return;
            try
            {
                var material = AssetDatabase.LoadAssetAtPath<Material>(Fixture);
                Assert.IsNotNull(material);
                Assert.Greater(material.GetVector("_AbtfPca").x, 0f, "_AbtfPca.x = k");
                Assert.IsNotNull(material.GetTexture("_AbtfPcaBasis") as Texture2DArray);
                Assert.IsNotNull(material.GetTexture("_AbtfPcaDecode"));
                var info = AssetDatabase.LoadAssetAtPath<AbtfMaterialInfo>(Fixture);
                Assert.AreEqual((int)material.GetVector("_AbtfPca").x / 2, info.layerCount, "k / 2 coefficient slices");
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }

        [Test]
        public void ACorruptFileLogsTheNativeMessage()
        {
            File.WriteAllBytes(Fixture, new byte[] { 0x41, 0x42, 0x54, 0x46, 0, 1, 2, 3 });
            try
            {
                UnityEngine.TestTools.LogAssert.Expect(LogType.Error, new System.Text.RegularExpressions.Regex("abtf_open"));
                AssetDatabase.ImportAsset(Fixture, ImportAssetOptions.ForceSynchronousImport);
                Assert.IsNull(AssetDatabase.LoadAssetAtPath<Material>(Fixture));
            }
            finally
            {
                AssetDatabase.DeleteAsset(Fixture);
            }
        }
    }
}
